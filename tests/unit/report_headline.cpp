// The verdict of a run (report/headline.hpp) on constructed summaries: which claims a summary
// touches, and the verdict of each for numbers resolved for, resolved against, and not
// resolved; the best and worst g0 model per quantity; value and sem read from their two trees.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/json.hpp"
#include "report/headline.hpp"

using namespace bedwave;
using report::Verdict;

namespace {

// compare.<path> = v and compare.sem.<path> = sem (two walks: an ordered object may move its
// members when one is added).
void put_at(json::Value& root, const std::string& path, double v) {
    json::Value* at = &root;
    std::size_t b = 0;
    while (true) {
        const std::size_t e = path.find('.', b);
        at = &(*at)[path.substr(b, e == std::string::npos ? std::string::npos : e - b)];
        if (e == std::string::npos) break;
        b = e + 1;
    }
    *at = v;
}
void put(json::Value& s, const std::string& path, double v, double sem) {
    put_at(s, "compare." + path, v);
    put_at(s, "compare.sem." + path, sem);
}

const report::Claim* find(const std::vector<report::Claim>& cs, const std::string& prefix) {
    for (const auto& c : cs)
        if (c.claim.rfind(prefix, 0) == 0) return &c;
    return nullptr;
}

json::Value summary_with(double T_ratio, double T_sem, double speed, double speed_sem) {
    json::Value s = json::Value::object();
    s["dem"]["wave"]["present"] = true;
    s["dem"]["wave"]["speed"] = speed;
    s["dem"]["estimates"]["speed"]["value"] = speed;
    s["dem"]["estimates"]["speed"]["sem"] = speed_sem;
    s["dem"]["estimates"]["phi_plateau"]["value"] = 0.63;
    s["dem"]["estimates"]["phi_plateau"]["sem"] = 0.001;
    const std::string C = "branches.compaction.";
    put(s, C + "compaction_over_dilation.T_median", T_ratio, T_sem);
    put(s, C + "compaction_over_dilation.pressure_median", 18.0, 0.6);
    return s;
}

}  // namespace

TEST(ReportHeadline, MeasuredReadsTheValueAndItsSem) {
    json::Value s = summary_with(13.4, 0.11, 0.4454, 0.0009);
    const report::Measured t =
        report::measured(s, "compare.branches.compaction.compaction_over_dilation.T_median");
    EXPECT_DOUBLE_EQ(t.value, 13.4);
    EXPECT_DOUBLE_EQ(t.sem, 0.11);
    const report::Measured c = report::measured(s, "dem.estimates.speed");
    EXPECT_DOUBLE_EQ(c.value, 0.4454);
    EXPECT_DOUBLE_EQ(c.sem, 0.0009);
    EXPECT_FALSE(report::measured(s, "compare.branches.nothing").known());
    EXPECT_TRUE(c.differs_from(0.44));     // 0.0054 > 2 x 0.0009
    EXPECT_FALSE(c.differs_from(0.4445));  // 0.0009 < 2 x 0.0009
    EXPECT_FALSE(c.scaled);
    // Realizations that disagree: the error grown by the Birge ratio (sem_scaled) is the one
    // judged with, and said to be; a sem_scaled equal to the sem changes nothing.
    s["dem"]["estimates"]["speed"]["sem_scaled"] = 0.004;
    const report::Measured g = report::measured(s, "dem.estimates.speed");
    EXPECT_DOUBLE_EQ(g.sem, 0.004);
    EXPECT_TRUE(g.scaled);
    EXPECT_FALSE(g.differs_from(0.44));  // 0.0054 < 2 x 0.004
    s["dem"]["estimates"]["speed"]["sem_scaled"] = 0.0009;
    EXPECT_FALSE(report::measured(s, "dem.estimates.speed").scaled);
}

TEST(ReportHeadline, ClaimsHoldFailOrStayUnresolvedByTwoStandardErrors) {
    // Resolved for: both ratios far above 1, the wave rises.
    {
        const auto cs = report::evaluate_claims(summary_with(13.4, 0.11, 0.4454, 0.0009));
        const report::Claim* rise = find(cs, "Waves rise as plugs");
        ASSERT_TRUE(rise);
        EXPECT_EQ(rise->verdict, Verdict::holds);
        EXPECT_NE(rise->number.find("0.4454 ± 0.0009"), std::string::npos) << rise->number;
        const report::Claim* br = find(cs, "T and Tr(sigma)/3 lie on two branches");
        ASSERT_TRUE(br);
        EXPECT_EQ(br->verdict, Verdict::holds);
        EXPECT_NE(br->number.find("T 13.40 ± 0.11"), std::string::npos) << br->number;
        // Not touched: no reduced pressure, no viscosities, no rates in this summary.
        EXPECT_FALSE(find(cs, "Tr(sigma)/(3 phi T)"));
        EXPECT_FALSE(find(cs, "The bulk viscosity"));
        EXPECT_FALSE(find(cs, "(du_z/dz)/sqrt(T)"));
        EXPECT_EQ(cs.size(), 2u);
    }
    // Not resolved: T ratio 1.1 +- 0.2, speed 0.001 +- 0.002.
    {
        const auto cs = report::evaluate_claims(summary_with(1.1, 0.2, 0.001, 0.002));
        EXPECT_EQ(find(cs, "Waves rise")->verdict, Verdict::undetermined);
        // Within two standard errors of 1: neither shown nor ruled out.
        EXPECT_EQ(find(cs, "T and Tr(sigma)/3")->verdict, Verdict::undetermined);
    }
    // Resolved against: the compaction branch colder (0.5 +- 0.1), the wave falling.
    {
        const auto cs = report::evaluate_claims(summary_with(0.5, 0.1, -0.2, 0.01));
        EXPECT_EQ(find(cs, "Waves rise")->verdict, Verdict::fails);
        EXPECT_EQ(find(cs, "T and Tr(sigma)/3")->verdict, Verdict::fails);
    }
    // No wave: the first claim fails, whatever the speed.
    {
        json::Value s = summary_with(13.4, 0.11, 0.4454, 0.0009);
        s["dem"]["wave"]["present"] = false;
        EXPECT_EQ(find(report::evaluate_claims(s), "Waves rise")->verdict, Verdict::fails);
    }
}

// A bed at rest (dem.wave.travelling = false: a frozen pattern, the amps set's 6 box) touches
// none of the claims, and standing_pattern says how little it moved; a wave that travelled (or a
// summary written before the key) is judged as before.
TEST(ReportHeadline, ABedAtRestTouchesNoClaim) {
    json::Value s = summary_with(13.4, 0.11, 4.6e-6, 1.6e-6);
    EXPECT_EQ(report::evaluate_claims(s).size(), 2u);
    EXPECT_EQ(report::standing_pattern(s["dem"]), "");
    s["dem"]["wave"]["travelling"] = true;
    EXPECT_EQ(report::evaluate_claims(s).size(), 2u);
    EXPECT_EQ(report::standing_pattern(s["dem"]), "");
    s["dem"]["wave"]["travelling"] = false;
    s["dem"]["wave"]["travelled_wavelengths"] = 0.0015;
    s["dem"]["wave"]["travelled_wavelengths_sem"] = 0.0005;
    s["dem"]["wave"]["travel_duration"] = 999.7;
    EXPECT_TRUE(report::evaluate_claims(s).empty());
    EXPECT_EQ(report::standing_pattern(s["dem"]),
              "it moved 0.0015 ± 0.0005 of a wavelength in 999.7 time units (speed "
              "0.0000046 ± 0.0000016), box T n/a");
    // No wave at all is "no wave", not "at rest".
    s["dem"]["wave"]["present"] = false;
    EXPECT_EQ(report::standing_pattern(s["dem"]), "");
    EXPECT_EQ(find(report::evaluate_claims(s), "Waves rise")->verdict, Verdict::fails);
}

// The vfs 0.52 case (docs/reproduction.md): the median T ratio over the points, 20 +- 10, sits on
// the steep rise to the plug and resolves nothing; the geometric mean over the middle of the
// branch, 6.25 +- 0.04, decides the claim, and the number shows both.
TEST(ReportHeadline, TwoBranchesJudgedOverTheMiddleOfTheBranch) {
    json::Value s = summary_with(19.7, 9.5, 0.362, 0.0015);
    EXPECT_EQ(find(report::evaluate_claims(s), "T and Tr(sigma)/3")->verdict,
              Verdict::undetermined);
    const std::string R = "branches.compaction.compaction_over_dilation.";
    put(s, R + "band_T", 6.248, 0.036);
    put(s, R + "band_pressure", 50.55, 0.91);
    s["compare"]["branches"]["compaction"]["compaction_over_dilation"]["band_phi"] =
        json::Value::array({0.281, 0.515});
    const report::Claim* br = find(report::evaluate_claims(s), "T and Tr(sigma)/3");
    ASSERT_TRUE(br);
    EXPECT_EQ(br->verdict, Verdict::holds);
    EXPECT_NE(br->number.find("(phi 0.28 - 0.52): T 6.25 ± 0.04"), std::string::npos) << br->number;
    EXPECT_NE(br->number.find("median over the points: T 20 ± 10"), std::string::npos)
        << br->number;
    // A band ratio within two standard errors of 1 leaves it open, whatever the median says.
    put(s, R + "band_T", 1.05, 0.04);
    EXPECT_EQ(find(report::evaluate_claims(s), "T and Tr(sigma)/3")->verdict,
              Verdict::undetermined);
}

TEST(ReportHeadline, ViscosityRatioClaimsAgainstKtgmsOwnRatio) {
    json::Value s = summary_with(13.4, 0.11, 0.4454, 0.0009);
    const std::string C = "branches.compaction.";
    put(s, C + "mu_b_over_mu_s", 3.9, 0.3);
    put(s, C + "mu_b2_over_mu_s", 0.93, 0.07);
    // KTGM's own ratio above 1 (dense), and the DEM above it by 3.4 +- 0.3 / 1.2 +- 0.3.
    s["compare"]["branches"]["compaction"]["g0_models"]["carnahan-starling"]["mu_b_over_mu_s"] =
        1.14;
    s["compare"]["branches"]["compaction"]["g0_models"]["bagnold"]["mu_b_over_mu_s"] = 1.23;
    put(s, C + "g0_models.carnahan-starling.mu_b_over_mu_s_dem_factor", 3.4, 0.3);
    put(s, C + "g0_models.bagnold.mu_b_over_mu_s_dem_factor", 1.2, 0.3);
    auto cs = report::evaluate_claims(s);
    const report::Claim* bulk = find(cs, "The bulk viscosity");
    ASSERT_TRUE(bulk);
    EXPECT_EQ(bulk->verdict, Verdict::holds);
    // The second estimate below 1 is said, not judged.
    EXPECT_NE(bulk->number.find("does not hold here"), std::string::npos) << bulk->number;
    const report::Claim* own = find(cs, "KTGM has mu_b < mu_s");
    ASSERT_TRUE(own);
    EXPECT_EQ(own->verdict, Verdict::fails);  // KTGM's own ratio is above 1 for both
    const report::Claim* factor = find(cs, "The measured mu_b/mu_s exceeds KTGM");
    ASSERT_TRUE(factor);
    // bagnold's 1.2 +- 0.3 is not resolved from 1: the claim is not resolved for every model.
    EXPECT_EQ(factor->verdict, Verdict::undetermined);
    put(s, C + "g0_models.bagnold.mu_b_over_mu_s_dem_factor", 3.0, 0.3);
    cs = report::evaluate_claims(s);
    EXPECT_EQ(find(cs, "The measured mu_b/mu_s exceeds KTGM")->verdict, Verdict::holds);
    // Dilute: KTGM's own ratio below 1 for every model, the paper's contrast holds.
    s["compare"]["branches"]["compaction"]["g0_models"]["carnahan-starling"]["mu_b_over_mu_s"] =
        0.8;
    s["compare"]["branches"]["compaction"]["g0_models"]["bagnold"]["mu_b_over_mu_s"] = 0.9;
    EXPECT_EQ(find(report::evaluate_claims(s), "KTGM has mu_b < mu_s")->verdict, Verdict::holds);
}

TEST(ReportHeadline, NormalStressAndRateClaims) {
    json::Value s = json::Value::object();
    const std::string C = "branches.compaction.";
    put(s, C + "median_sigma_zz_over_xx", 1.31, 0.04);
    put(s, C + "median_sigma_yy_over_xx", 1.02, 0.03);
    s["dem"]["wave"]["branches"]["max_abs_rate_compaction"] = 2.96;
    s["dem"]["wave"]["branches"]["max_abs_rate_dilation"] = 0.3;
    auto cs = report::evaluate_claims(s);
    EXPECT_EQ(find(cs, "sigma_zz > sigma_xx")->verdict, Verdict::holds);
    EXPECT_EQ(find(cs, "(du_z/dz)/sqrt(T)")->verdict, Verdict::undetermined);  // one branch 0.3
    // sigma_yy as far from sigma_xx as sigma_zz: not "sigma_xx = sigma_yy".
    put(s, C + "median_sigma_yy_over_xx", 1.25, 0.03);
    EXPECT_EQ(find(report::evaluate_claims(s), "sigma_zz > sigma_xx")->verdict, Verdict::fails);
}

TEST(ReportHeadline, KtgmDistanceKeepsTheBestAndTheWorstModel) {
    json::Value s = json::Value::object();
    const std::string b = "branches.dilation.g0_models.";
    put(s, b + "carnahan-starling.pressure.median_abs_rel_error", 1.10, 0.008);
    put(s, b + "ma-ahmadi.pressure.median_abs_rel_error", 1.02, 0.007);
    put(s, b + "lun-savage.pressure.median_abs_rel_error", 2.2, 0.1);
    s["compare"]["branches"]["dilation"]["g0_models"]["lun-savage"]["pressure"]["mean_rel_error"] =
        2.0;
    const auto d = report::ktgm_distance(s);
    ASSERT_EQ(d.size(), 1u);  // one branch, one quantity present
    EXPECT_EQ(d[0].branch, "dilation");
    EXPECT_EQ(d[0].key, "pressure");
    EXPECT_EQ(d[0].best, "ma-ahmadi");
    EXPECT_DOUBLE_EQ(d[0].best_error.value, 1.02);
    EXPECT_DOUBLE_EQ(d[0].best_error.sem, 0.007);
    EXPECT_EQ(d[0].worst, "lun-savage");
    EXPECT_DOUBLE_EQ(d[0].worst_signed, 2.0);
    EXPECT_EQ(report::compared_g0_models(s),
              (std::vector<std::string>{"carnahan-starling", "ma-ahmadi", "lun-savage"}));
}

namespace {

// compare.<path> = {value, sem}: how the stress analyses store their numbers.
void put_pair(json::Value& s, const std::string& path, double v, double sem) {
    put_at(s, "compare." + path + ".value", v);
    put_at(s, "compare." + path + ".sem", sem);
}

json::Value stress_summary(double log10_burnett, double xx_yy, double min_p, const char* branch,
                           double log10_rumpf) {
    json::Value s = json::Value::object();
    s["compare"]["burnett"]["applies"] = true;
    put_pair(s, "burnett.ratio_of_maxima", std::pow(10.0, log10_burnett), 100.0);
    put_pair(s, "burnett.log10_ratio_of_maxima", log10_burnett, 0.2);
    s["compare"]["normal_stresses"]["applies"] = true;
    s["compare"]["normal_stresses"]["shear"]["applies"] = true;
    put_pair(s, "normal_stresses.xx_yy_over_zz_xx.compaction", xx_yy, 0.05);
    put_pair(s, "normal_stresses.xx_yy_over_zz_xx.all", xx_yy, 0.05);
    s["compare"]["tensile"]["applies"] = true;
    s["compare"]["tensile"]["branch_at_min"] = branch;
    put_pair(s, "tensile.min_pressure", min_p, 0.01);
    put_pair(s, "tensile.ratio", std::pow(10.0, log10_rumpf), 2.0);
    put_pair(s, "tensile.log10_ratio", log10_rumpf, 0.1);
    return s;
}

}  // namespace

TEST(ReportHeadline, MeasuredReadsAValueSemPair) {
    const json::Value s = stress_summary(3.0, 0.1, -0.1, "dilation", 1.0);
    const report::Measured m = report::measured(s, "compare.tensile.min_pressure");
    EXPECT_DOUBLE_EQ(m.value, -0.1);
    EXPECT_DOUBLE_EQ(m.sem, 0.01);
    EXPECT_TRUE(m.below(-0.07));  // -0.1 + 0.02
    EXPECT_FALSE(m.below(-0.09));
    EXPECT_TRUE(m.above(-0.13));
    EXPECT_FALSE(m.above(-0.11));
}

// The claims of the appendix and of cohesion: holds, does not hold, not resolved.
TEST(ReportHeadline, StressClaims) {
    const char* burnett = "sigma_zz - sigma_xx is not a Burnett-order effect";
    const char* sheared = "A sheared bed keeps";
    const char* tension = "A cohesive bed is in tension";
    const char* rumpf = "The tensile strength is about an order of magnitude";
    {
        const auto cs = report::evaluate_claims(stress_summary(3.0, 0.1, -0.1, "dilation", 1.0));
        EXPECT_EQ(find(cs, burnett)->verdict, Verdict::holds);  // log10 3 +- 0.2 above 1
        EXPECT_EQ(find(cs, sheared)->verdict, Verdict::holds);  // 0.1 + 0.1 below 1/3
        EXPECT_EQ(find(cs, tension)->verdict, Verdict::holds);
        EXPECT_EQ(find(cs, rumpf)->verdict, Verdict::holds);  // log10 1 within 1 +- 0.477
    }
    {
        const auto cs = report::evaluate_claims(stress_summary(-0.5, 0.6, -0.1, "compaction", 2.0));
        EXPECT_EQ(find(cs, burnett)->verdict, Verdict::fails);  // the estimate exceeds it
        EXPECT_EQ(find(cs, sheared)->verdict, Verdict::fails);
        EXPECT_EQ(find(cs, tension)->verdict, Verdict::fails);  // tensile, but not in dilation
        EXPECT_EQ(find(cs, rumpf)->verdict, Verdict::fails);    // a hundred
    }
    {
        const auto cs = report::evaluate_claims(stress_summary(1.2, 0.3, 0.01, "dilation", 1.0));
        EXPECT_EQ(find(cs, burnett)->verdict, Verdict::undetermined);  // 1.2 - 0.4 < 1
        EXPECT_EQ(find(cs, sheared)->verdict, Verdict::undetermined);
        EXPECT_EQ(find(cs, tension)->verdict, Verdict::undetermined);  // 0.01 +- 0.02
        EXPECT_FALSE(find(cs, rumpf));  // no tension resolved: no strength to judge
    }
    // An analysis that does not apply makes no claim.
    json::Value s = stress_summary(3.0, 0.1, -0.1, "dilation", 1.0);
    s["compare"]["normal_stresses"]["shear"]["applies"] = false;
    s["compare"]["tensile"]["applies"] = false;
    const auto cs = report::evaluate_claims(s);
    EXPECT_TRUE(find(cs, burnett));
    EXPECT_FALSE(find(cs, sheared));
    EXPECT_FALSE(find(cs, tension));
    EXPECT_FALSE(find(cs, rumpf));
}
