// The appendix analyses and the tensile strength (compare/stress_analyses.hpp) on synthetic
// profiles with hand-computed answers: the Burnett estimate of a prescribed phi and du_z/dz,
// the normal-stress differences and their ratio, the shear viscosity's sign and value on a
// linear sigma_xy and against KTGM, Rumpf at a known phi and Bo; that each analysis that does
// not apply says why; the standard errors from replicas by hand; sigma_xy read from results.h5
// (and its absence in older files tolerated).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <unistd.h>

#include "closures/ktgm.hpp"
#include "compare/profiles.hpp"
#include "compare/replica_errors.hpp"
#include "compare/stress_analyses.hpp"
#include "core/h5.hpp"
#include "core/json.hpp"
#include "tests/unit/compare_synthetic.hpp"

using namespace bedwave;
using namespace bedwave::compare;

namespace {

constexpr double kPi = std::numbers::pi;

// A periodic profile of n points on [0, L): u_z = A sin(k z), so du_z/dz (the library's
// central difference) is D cos(k z), D = A sin(k dz)/dz: negative (compaction) for k z in
// (pi/2, 3 pi/2), positive (dilation) elsewhere; z = 0 and z = L/2 are grid points (n even).
struct Profile {
    int n = 200;
    double L = 10.0, A = 0.2;
    double k() const { return 2.0 * kPi / L; }
    double dz() const { return L / n; }
    double D() const { return A * std::sin(k() * dz()) / dz(); }
    std::vector<double> z() const {
        std::vector<double> v;
        for (int i = 0; i < n; ++i) v.push_back(i * dz());
        return v;
    }
    std::vector<double> u() const {
        std::vector<double> v;
        for (double x : z()) v.push_back(A * std::sin(k() * x));
        return v;
    }
    std::vector<double> constant(double c) const { return std::vector<double>(n, c); }
    // Profiles from phi, T and the three normal stresses (g at contact 2 everywhere).
    DemProfiles build(const std::vector<double>& phi, const std::vector<double>& T,
                      const std::vector<double>& sxx, const std::vector<double>& syy,
                      const std::vector<double>& szz) const {
        return DemProfiles::from_fields(z(), phi, u(), T, sxx, syy, szz, constant(2.0));
    }
};

StressOptions options() {
    StressOptions o;
    o.g0_models = {"carnahan-starling"};
    return o;
}

// phi = 1/2 (lambda = sqrt(2)/36, lambda^2 = 1/648), sigma_zz - sigma_xx = f times the Burnett
// estimate: every ratio is f.
DemProfiles burnett_profile(const Profile& pr, double f) {
    std::vector<double> sxx, szz;
    for (double x : pr.z()) {
        const double d = pr.D() * std::cos(pr.k() * x);
        sxx.push_back(1.0);
        szz.push_back(1.0 + f * 0.5 / 648.0 * d * d);
    }
    return pr.build(pr.constant(0.5), pr.constant(0.01), sxx, sxx, szz);
}

}  // namespace

TEST(StressAnalyses, BurnettEstimateOfAPrescribedProfile) {
    const Profile pr;
    const DemProfiles p = burnett_profile(pr, 10.0);
    const StressAnalyses a = analyse_stresses(p, options());
    const BurnettAnalysis& b = a.burnett;
    ASSERT_TRUE(b.applies);
    EXPECT_EQ(b.C, 1.0);
    ASSERT_EQ(b.estimate.size(), p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        EXPECT_NEAR(b.mean_free_path[i], std::sqrt(2.0) / 36.0, 1e-15);
        const double d = p.dudz.mean[i];
        EXPECT_NEAR(b.estimate[i], 0.5 * d * d / 648.0, 1e-18);
    }
    // The largest rate is D, at z = 0.
    EXPECT_NEAR(b.max_abs_estimate, 0.5 * pr.D() * pr.D() / 648.0, 1e-16);
    EXPECT_NEAR(b.max_abs_measured, 10.0 * b.max_abs_estimate, 1e-15);
    EXPECT_NEAR(b.ratio_of_maxima, 10.0, 1e-9);
    EXPECT_NEAR(b.median_ratio.compaction, 10.0, 1e-9);
    EXPECT_NEAR(b.median_ratio.dilation, 10.0, 1e-9);
    EXPECT_NEAR(b.median_ratio.all, 10.0, 1e-9);
    EXPECT_GT(b.points_compaction, 50u);
    EXPECT_GT(b.points_dilation, 50u);
    // C scales the estimate.
    StressOptions o = options();
    o.burnett_C = 2.0;
    EXPECT_NEAR(analyse_stresses(p, o).burnett.ratio_of_maxima, 5.0, 1e-9);
}

// (sigma_zz - sigma_xx) = 0.3 P and (sigma_xx - sigma_yy) = 0.03 P with Tr(sigma)/3 = P > 0:
// the normalised difference is 0.3 at every point and the ratio of the mean differences 0.1.
TEST(StressAnalyses, NormalStressDifferencesAndTheirRatio) {
    const Profile pr;
    std::vector<double> sxx, syy, szz, P;
    for (double x : pr.z()) {
        const double p = 2.0 + std::sin(pr.k() * x);
        const double d1 = 0.3 * p, d2 = 0.03 * p;
        const double xx = p - (d1 - d2) / 3.0;
        sxx.push_back(xx);
        syy.push_back(xx - d2);
        szz.push_back(xx + d1);
        P.push_back(p);
    }
    const DemProfiles p = pr.build(pr.constant(0.4), pr.constant(0.01), sxx, syy, szz);
    const StressAnalyses a = analyse_stresses(p, options());
    ASSERT_TRUE(a.normal.applies);
    EXPECT_NEAR(a.burnett.normalised_difference.compaction, 0.3, 1e-12);
    EXPECT_NEAR(a.burnett.normalised_difference.dilation, 0.3, 1e-12);
    EXPECT_NEAR(a.burnett.normalised_difference.all, 0.3, 1e-12);
    // z-mean of P over the whole period is 2.
    EXPECT_NEAR(a.normal.mean_zz_minus_xx.all, 0.6, 1e-12);
    EXPECT_NEAR(a.normal.mean_xx_minus_yy.all, 0.06, 1e-12);
    for (double r : {a.normal.xx_yy_over_zz_xx.compaction, a.normal.xx_yy_over_zz_xx.dilation,
                     a.normal.xx_yy_over_zz_xx.all})
        EXPECT_NEAR(r, 0.1, 1e-12);
    // Without shear the viscosity of simple shear is not measured, and says why.
    EXPECT_FALSE(a.normal.shear.applies);
    EXPECT_NE(a.normal.shear.reason.find("box.shear_rate = 0"), std::string::npos);
}

// Compression-positive stress (SPEC 2.5): simple shear du_x/dy = g > 0 has sigma_xy = -mu g
// (the x momentum flows down the velocity gradient, to -y; the LAMMPS cross-check measures
// sigma_xy < 0 in a sheared granular gas, tests/verification/app_lammps_cohesion_shear.cpp),
// so a positive viscosity needs the minus sign of mu_shear = -sigma_xy / shear_rate.
TEST(StressAnalyses, ShearViscosityOfALinearShearStress) {
    const Profile pr;
    DemProfiles p = pr.build(pr.constant(0.4), pr.constant(0.01), pr.constant(1.0),
                             pr.constant(1.0), pr.constant(1.0));
    const double g = 0.2;
    double mean_mu = 0.0;
    for (double x : p.z) {
        const double mu = 0.5 + 0.1 * x;  // linear in z: sigma_xy = -g mu
        p.sigma_xy.mean.push_back(-g * mu);
        mean_mu += mu / pr.n;
    }
    StressOptions o = options();
    o.shear_rate = g;
    const ShearViscosityAnalysis s = analyse_stresses(p, o).normal.shear;
    ASSERT_TRUE(s.applies) << s.reason;
    for (std::size_t i = 0; i < p.size(); ++i)
        EXPECT_NEAR(s.mu_shear[i], 0.5 + 0.1 * p.z[i], 1e-14);
    EXPECT_GT(s.mean_mu_shear, 0.0);
    EXPECT_NEAR(s.mean_mu_shear, mean_mu, 1e-12);
    // The same flow sheared the other way round: sigma_xy and du_x/dy both change sign.
    DemProfiles q = p;
    for (double& x : q.sigma_xy.mean) x = -x;
    o.shear_rate = -g;
    EXPECT_NEAR(analyse_stresses(q, o).normal.shear.mean_mu_shear, mean_mu, 1e-12);
}

// sigma_xy = -g * 2 mu_s,KTGM(phi, T): the DEM's viscosity is twice KTGM's everywhere.
TEST(StressAnalyses, ShearViscosityAgainstKtgm) {
    const Profile pr;
    std::vector<double> phi, T;
    for (double x : pr.z()) {
        phi.push_back(0.4 + 0.1 * std::sin(pr.k() * x));
        T.push_back(0.01 + 0.005 * std::cos(pr.k() * x));
    }
    DemProfiles p = pr.build(phi, T, pr.constant(1.0), pr.constant(1.0), pr.constant(1.0));
    closures::KtgmParams kp;
    kp.restitution = 0.9;
    const double g = 0.2;
    double mean_ktgm = 0.0;
    for (int i = 0; i < pr.n; ++i) {
        const double mu = closures::shear_viscosity(phi[i], T[i], kp);
        p.sigma_xy.mean.push_back(-g * 2.0 * mu);
        mean_ktgm += mu / pr.n;
    }
    StressOptions o = options();
    o.shear_rate = g;
    o.g0_models = {"carnahan-starling", "bagnold"};
    const ShearViscosityAnalysis s = analyse_stresses(p, o).normal.shear;
    ASSERT_EQ(s.ktgm.size(), 2u);
    const KtgmShearViscosity& cs = s.ktgm[0];
    EXPECT_EQ(cs.g0_model, "carnahan-starling");
    EXPECT_EQ(cs.points, p.size());
    EXPECT_NEAR(cs.mean_mu_s, mean_ktgm, 1e-14);
    EXPECT_NEAR(cs.ratio_of_means, 2.0, 1e-12);
    EXPECT_NEAR(cs.median_ratio, 2.0, 1e-12);
    // Another g0 gives another KTGM viscosity, so another ratio.
    EXPECT_GT(std::fabs(s.ktgm[1].ratio_of_means - 2.0), 0.1);
    // A file without sigma_xy: the reason names it.
    p.sigma_xy.mean.clear();
    const ShearViscosityAnalysis none = analyse_stresses(p, o).normal.shear;
    EXPECT_FALSE(none.applies);
    EXPECT_NE(none.reason.find("sigma_xy"), std::string::npos);
}

// Tr(sigma)/3 = 0.2 + 0.5 cos(k z): most negative, -0.3, at z = L/2, where phi = 0.45 and
// du_z/dz = -D (compaction). Rumpf there: (9/8)(0.45/0.55) Bo pi/6.
TEST(StressAnalyses, TensileStrengthAgainstRumpf) {
    const Profile pr;
    std::vector<double> phi, P;
    for (double x : pr.z()) {
        phi.push_back(0.45 + 0.1 * std::sin(pr.k() * x));
        P.push_back(0.2 + 0.5 * std::cos(pr.k() * x));
    }
    const DemProfiles p = pr.build(phi, pr.constant(0.01), P, P, P);
    StressOptions o = options();
    o.bond_number = 2.0;
    const TensileAnalysis t = analyse_stresses(p, o).tensile;
    ASSERT_TRUE(t.applies);
    EXPECT_TRUE(t.tensile);
    EXPECT_EQ(t.at, static_cast<std::size_t>(pr.n / 2));
    EXPECT_NEAR(t.force_at_contact, kPi / 3.0, 1e-15);
    EXPECT_NEAR(t.min_pressure, -0.3, 1e-12);
    EXPECT_NEAR(t.measured, 0.3, 1e-12);
    EXPECT_NEAR(t.z_at_min, 5.0, 1e-12);
    EXPECT_NEAR(t.phi_at_min, 0.45, 1e-12);
    EXPECT_EQ(t.branch_at_min, -1);
    const double rumpf = 9.0 / 8.0 * (0.45 / 0.55) * kPi / 3.0;
    EXPECT_NEAR(t.rumpf, rumpf, 1e-12);
    EXPECT_NEAR(t.ratio, rumpf / 0.3, 1e-10);
    // The plateau: the mean phi within 0.01 of the largest (0.55 at z = L/4).
    double s = 0.0;
    int n = 0;
    for (double x : phi)
        if (x >= 0.55 - 0.01) {
            s += x;
            ++n;
        }
    EXPECT_NEAR(t.phi_plateau, s / n, 1e-14);
    EXPECT_NEAR(t.rumpf_at_plateau, 9.0 / 8.0 * (s / n) / (1.0 - s / n) * kPi / 3.0, 1e-12);

    const json::Value sum = stress_summary(analyse_stresses(p, o), json::Value::object());
    const json::Value& ts = sum.at("tensile");
    EXPECT_TRUE(ts.at("tensile").get<bool>());
    EXPECT_EQ(ts.at("branch_at_min").get<std::string>(), "compaction");
    EXPECT_NEAR(ts.at("measured").at("value").get<double>(), 0.3, 1e-12);
    EXPECT_TRUE(ts.at("measured").at("sem").is_null());  // no replicas, no error
    EXPECT_NEAR(ts.at("ratio").at("value").get<double>(), rumpf / 0.3, 1e-10);
}

TEST(StressAnalyses, NotTensileAndNoCohesionSayWhy) {
    const Profile pr;
    std::vector<double> P;
    for (double x : pr.z()) P.push_back(1.0 + 0.5 * std::cos(pr.k() * x));
    const DemProfiles p = pr.build(pr.constant(0.45), pr.constant(0.01), P, P, P);
    StressOptions o = options();
    o.bond_number = 1.0;
    const StressAnalyses a = analyse_stresses(p, o);
    ASSERT_TRUE(a.tensile.applies);
    EXPECT_FALSE(a.tensile.tensile);
    EXPECT_NEAR(a.tensile.min_pressure, 0.5, 1e-12);
    EXPECT_TRUE(std::isnan(a.tensile.ratio));
    const json::Value ts = stress_summary(a, json::Value::object()).at("tensile");
    EXPECT_FALSE(ts.at("tensile").get<bool>());
    EXPECT_NE(ts.at("note").get<std::string>().find("not tensile"), std::string::npos);
    EXPECT_FALSE(ts.contains("measured"));
    EXPECT_FALSE(ts.contains("ratio"));
    EXPECT_NEAR(ts.at("min_pressure").at("value").get<double>(), 0.5, 1e-12);
    // Bo = 0: not computed, and the reason names the key.
    o.bond_number = 0.0;
    const json::Value none = stress_summary(analyse_stresses(p, o), json::Value::object());
    EXPECT_FALSE(none.at("tensile").at("applies").get<bool>());
    EXPECT_NE(none.at("tensile").at("reason").get<std::string>().find("particles.bond_number"),
              std::string::npos);
    EXPECT_FALSE(none.at("tensile").contains("min_pressure"));
    EXPECT_FALSE(none.at("normal_stresses").at("shear").at("applies").get<bool>());
    EXPECT_TRUE(none.at("burnett").at("applies").get<bool>());
    EXPECT_TRUE(none.at("normal_stresses").at("applies").get<bool>());
}

// Four replicas whose normal-stress difference is f = 1, 2, 3, 4 times 10 Burnett estimates:
// ratio_of_maxima 10 f, sem = sqrt(c) sd = 2 sqrt(500/3) for c = 4; every per-point ratio too.
TEST(StressAnalyses, StandardErrorsFromReplicas) {
    const Profile pr;
    const StressOptions o = options();
    const StressAnalyses full = analyse_stresses(burnett_profile(pr, 25.0), o);
    std::vector<DemProfiles> reps;
    for (double f : {10.0, 20.0, 30.0, 40.0}) reps.push_back(burnett_profile(pr, f));
    const StressErrors e = stress_errors(full, reps, o, 4.0);
    EXPECT_EQ(e.resamples, 4u);
    EXPECT_EQ(e.failed_replicas, 0u);
    const double want = 2.0 * std::sqrt(500.0 / 3.0);
    const json::Value* s = json::find_path(e.sem, "burnett.ratio_of_maxima");
    ASSERT_NE(s, nullptr);
    EXPECT_NEAR(s->get<double>(), want, 1e-8 * want);
    const json::Value sum = stress_summary(full, e.sem);
    const json::Value& r = sum.at("burnett").at("ratio_of_maxima");
    EXPECT_NEAR(r.at("value").get<double>(), 25.0, 1e-8);
    EXPECT_NEAR(r.at("sem").get<double>(), want, 1e-8 * want);
    EXPECT_NEAR(sum.at("burnett").at("median_ratio").at("compaction").at("sem").get<double>(), want,
                1e-8 * want);
    // The estimate does not depend on the stress: its error is 0, not null.
    EXPECT_NEAR(sum.at("burnett").at("max_abs_estimate").at("sem").get<double>(), 0.0, 1e-18);
    // A variance correction below 1 (or NaN) is taken as 1.
    EXPECT_EQ(stress_errors(full, reps, o, std::nan("")).variance_correction, 1.0);

    const std::string path = (std::filesystem::temp_directory_path() /
                              ("bedwave_stress_sem_" + std::to_string(::getpid()) + ".h5"))
                                 .string();
    {
        H5Out out(path);
        write_stress_analyses(out, full, &e);
    }
    {
        const H5In in(path);
        const auto ratio_sem = in.read("/compare/burnett/ratio_sem");
        ASSERT_EQ(ratio_sem.size(), full.z.size());
        for (std::size_t i = 0; i < ratio_sem.size(); ++i) {
            if (std::fabs(std::cos(pr.k() * full.z[i])) < 1e-9) continue;  // estimate 0
            EXPECT_NEAR(ratio_sem[i], want, 1e-6 * want) << i;
        }
        EXPECT_EQ(in.read("/compare/burnett/z"), full.z);
        EXPECT_EQ(in.read_attribute_int("/compare/burnett", "applies"), 1);
        EXPECT_EQ(in.read_attribute_int("/compare/tensile", "applies"), 0);
        EXPECT_NE(in.read_attribute_string("/compare/tensile", "reason").find("bond_number"),
                  std::string::npos);
        EXPECT_EQ(in.read_attribute_int("/compare/normal_stresses/shear", "applies"), 0);
        EXPECT_TRUE(in.exists("/compare/normal_stresses/zz_minus_xx_sem"));
        EXPECT_FALSE(in.exists("/compare/tensile/rumpf"));
    }
    std::filesystem::remove(path);
}

// Replicas of the tensile profile with Tr(sigma)/3 = 0.2 + a cos(k z), a = 0.5 ... 0.8: the
// measured strength a - 0.2 = 0.3 ... 0.6 (sd^2 = 0.05/3); Rumpf is the same in every one (the
// minimum stays at phi = 0.45), so the log10 ratio's error is that of -log10(measured).
TEST(StressAnalyses, TensileStandardErrorsFromReplicas) {
    const Profile pr;
    auto profile = [&](double a) {
        std::vector<double> phi, P;
        for (double x : pr.z()) {
            phi.push_back(0.45 + 0.1 * std::sin(pr.k() * x));
            P.push_back(0.2 + a * std::cos(pr.k() * x));
        }
        return pr.build(phi, pr.constant(0.01), P, P, P);
    };
    StressOptions o = options();
    o.bond_number = 2.0;
    const StressAnalyses full = analyse_stresses(profile(0.65), o);
    std::vector<DemProfiles> reps;
    std::vector<double> logs;
    for (double a : {0.5, 0.6, 0.7, 0.8}) {
        reps.push_back(profile(a));
        logs.push_back(-std::log10(a - 0.2));
    }
    const StressErrors e = stress_errors(full, reps, o, 1.0);
    const json::Value t = stress_summary(full, e.sem).at("tensile");
    EXPECT_NEAR(t.at("measured").at("value").get<double>(), 0.45, 1e-12);
    EXPECT_NEAR(t.at("measured").at("sem").get<double>(), std::sqrt(0.05 / 3.0), 1e-12);
    EXPECT_NEAR(t.at("rumpf").at("sem").get<double>(), 0.0, 1e-12);
    double m = 0.0, ss = 0.0;
    for (double x : logs) m += x / 4.0;
    for (double x : logs) ss += (x - m) * (x - m);
    EXPECT_NEAR(t.at("log10_ratio").at("sem").get<double>(), std::sqrt(ss / 3.0), 1e-12);
    // A replica without tension has no ratio, so the ratio has no error; the measured
    // strength (minus the minimum) still has one.
    reps[0] = profile(0.1);
    const json::Value u = stress_summary(full, stress_errors(full, reps, o, 1.0).sem).at("tensile");
    EXPECT_TRUE(u.at("ratio").at("sem").is_null());
    EXPECT_TRUE(u.at("log10_ratio").at("sem").is_null());
    EXPECT_TRUE(std::isfinite(u.at("measured").at("sem").get<double>()));
}

TEST(StressAnalyses, ValueSemTree) {
    const json::Value v = json::parse(R"({"a": 1.5, "b": {"c": 2, "s": "x"}, "d": [1, 2]})");
    const json::Value s = json::parse(R"({"a": 0.1, "b": {"c": null}, "d": [0.5]})");
    const json::Value t = value_sem_tree(v, &s);
    EXPECT_EQ(t.at("a").at("value").get<double>(), 1.5);
    EXPECT_EQ(t.at("a").at("sem").get<double>(), 0.1);
    EXPECT_TRUE(t.at("b").at("c").at("sem").is_null());
    EXPECT_EQ(t.at("b").at("s").get<std::string>(), "x");
    EXPECT_EQ(t.at("d")[0].at("sem").get<double>(), 0.5);
    EXPECT_TRUE(t.at("d")[1].at("sem").is_null());
    EXPECT_TRUE(value_sem_tree(v, nullptr).at("a").at("sem").is_null());
}

// sigma_xy of /dem/profiles and /dem/bootstrap reads back; a file without it (written before
// the field was read) still reads, with sigma_xy empty.
TEST(StressAnalyses, SigmaXyFromResults) {
    test::Synthetic syn;
    syn.n = 40;
    const DemProfiles s = syn.build();
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("bedwave_stress_xy_" + std::to_string(::getpid()) + ".h5"))
                                 .string();
    {
        H5Out out(path);
        test::write_profile_means(out, s);
    }
    EXPECT_TRUE(read_dem_profiles(path).sigma_xy.mean.empty());
    std::vector<double> xy;
    for (int i = 0; i < syn.n; ++i) xy.push_back(-0.01 * i);
    {
        H5Out out(path, H5Mode::ReadWrite);
        out.write("/dem/profiles/sigma_xy", xy);
        const std::size_t B = 2, n = s.size();
        for (const auto& [name, fld] : test::profile_fields(s)) {
            std::vector<double> rows;
            for (std::size_t j = 0; j < B; ++j)
                rows.insert(rows.end(), fld->mean.begin(), fld->mean.end());
            out.write_2d(std::string("/dem/bootstrap/") + name, rows, B, n);
        }
        std::vector<double> rows = xy;
        for (double x : xy) rows.push_back(2.0 * x);
        out.write_2d("/dem/bootstrap/sigma_xy", rows, B, n);
    }
    EXPECT_EQ(read_dem_profiles(path).sigma_xy.mean, xy);
    const auto reps = read_dem_replicas(path);
    ASSERT_EQ(reps.size(), 2u);
    EXPECT_EQ(reps[0].sigma_xy.mean, xy);
    EXPECT_DOUBLE_EQ(reps[1].sigma_xy.mean[3], 2.0 * xy[3]);
    std::filesystem::remove(path);
}

// The Burnett-order sigma_xx - sigma_yy of the imposed shear: at phi = 1/2 (lambda^2 = 1/648)
// and du_x/dy = g the estimate is 0.5 g^2 / 648 at every point; with sigma_xx - sigma_yy = f
// times it on the compaction branch and 3 f on the dilation branch, the medians are f and 3 f
// and the ratio of the maxima 3 f. No shear: not computed.
TEST(StressAnalyses, BurnettEstimateOfTheImposedShear) {
    const Profile pr;
    const double g = 0.2, f = 40.0, est = 0.5 * g * g / 648.0;
    std::vector<double> sxx, syy;
    for (double x : pr.z()) {
        const bool compaction = std::cos(pr.k() * x) < 0.0;  // du_z/dz < 0
        sxx.push_back(1.0 + (compaction ? f : 3.0 * f) * est);
        syy.push_back(1.0);
    }
    DemProfiles p = pr.build(pr.constant(0.5), pr.constant(0.01), sxx, syy, pr.constant(1.0));
    p.sigma_xy.mean.assign(p.size(), -0.01);
    StressOptions o = options();
    o.shear_rate = g;
    const StressAnalyses a = analyse_stresses(p, o);
    const ShearViscosityAnalysis& s = a.normal.shear;
    ASSERT_TRUE(s.applies) << s.reason;
    ASSERT_EQ(s.burnett_xx_yy.size(), p.size());
    for (double e : s.burnett_xx_yy) EXPECT_NEAR(e, est, 1e-18);
    EXPECT_NEAR(s.xx_yy_against_burnett.max_abs_estimate, est, 1e-18);
    EXPECT_NEAR(s.xx_yy_against_burnett.max_abs_measured, 3.0 * f * est, 1e-15);
    EXPECT_NEAR(s.xx_yy_against_burnett.ratio_of_maxima, 3.0 * f, 1e-9);
    EXPECT_NEAR(s.xx_yy_against_burnett.log10_ratio_of_maxima, std::log10(3.0 * f), 1e-9);
    EXPECT_NEAR(s.xx_yy_against_burnett.median_ratio.compaction, f, 1e-9);
    EXPECT_NEAR(s.xx_yy_against_burnett.median_ratio.dilation, 3.0 * f, 1e-9);
    // In the summary numbers, under the shear analysis.
    const json::Value v = stress_numbers(a);
    EXPECT_NEAR(json::number_or_nan(
                    json::at_path(v, "normal_stresses.shear.burnett_xx_yy.ratio_of_maxima")),
                3.0 * f, 1e-9);
    // C scales it, as it does compare.burnett's.
    o.burnett_C = 2.0;
    EXPECT_NEAR(analyse_stresses(p, o).normal.shear.xx_yy_against_burnett.ratio_of_maxima, 1.5 * f,
                1e-9);
    o.shear_rate = 0.0;
    EXPECT_TRUE(analyse_stresses(p, o).normal.shear.burnett_xx_yy.empty());
}
