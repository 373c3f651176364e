// Cohesion and Lees-Edwards shear on the LAMMPS backend against the native engine (issue 17):
//  - pairs of particles inside the cohesion range (at rest, approaching, touching): the pair
//    forces LAMMPS reports (gran/hooke/history + the cohesion table, compute pair/local) and
//    the trajectories equal the native engine's;
//  - a small version of the bos scene (Bo = 2) and of the sheared appendix scene
//    (du_x/dy = 0.2): box temperature, Tr(sigma)/3, sigma_xy and U_s equal the native engine's
//    within their standard errors (the chaotic trajectories decorrelate: statistics, as in
//    app_lammps_crossval.cpp);
//  - the sheared box's first snapshot, before the trajectories decorrelate.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <vector>

#include "../unit/app_lammps_test_util.hpp"
#include "dem/diagnostics.hpp"
#include "dem/engine.hpp"
#include "dem_lammps/lammps_backend.hpp"
#include "dem_lammps/lammps_cohesion_table.hpp"
#include "pipeline/dem_backend.hpp"

using namespace bedwave;
using namespace bedwave::lammps_test;

namespace {

// Eight pairs, each far (> 3) from the others in a 16^3 box: gap (in units of delta, negative
// = overlap in d_p), the line of centres, and the velocity of the second particle (the first at
// rest).
struct PairSetup {
    double gap_over_delta;
    double overlap;  // used when gap_over_delta == 0
    std::array<double, 3> n;
    std::array<double, 3> v;
};
const std::vector<PairSetup>& pair_setups() {
    static const std::vector<PairSetup> p = {
        {50.0, 0.0, {1, 0, 0}, {0, 0, 0}},           // at rest, attracted to contact
        {99.0, 0.0, {1, 1, 0}, {0, 0, 0}},           // at the edge of the range
        {10.0, 0.0, {1, 1, 1}, {0, 0, 0}},           // at rest
        {2.0, 0.0, {0, 0, 1}, {0, 0, 0}},            // just outside the minimum separation
        {0.5, 0.0, {0.3, -0.5, 0.8}, {0, 0, 0}},     // inside it: constant force
        {0.0, 1e-4, {0, 1, 0}, {0, 0, 0}},           // touching at rest
        {20.0, 0.0, {1, 0, 1}, {0.01, 0.005, 0.0}},  // approaching, with sliding (friction)
        {150.0, 0.0, {1, 0, 0}, {0, 0, 0}},          // outside the range: no force
    };
    return p;
}

constexpr double kDelta = 8e-6;

Scene pairs_scene(int particles = 16) {
    // N = round(phi V / (pi/6)) particles in a 16^3 box.
    const double phi = particles * dem::kMass / (16.0 * 16.0 * 16.0);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", phi);
    return parse_scene_string(
        std::string("[scene]\nstages = [\"dem\"]\n[box]\nsize = [16.0, 16.0, 16.0]\nphi_avg = ") +
        buf +
        "\ngravity = 0\n[particles]\nstiffness = 2e4\nbond_number = 2\nfriction = 0.5\n"
        "[gas]\nenabled = false\n[dem]\ndt_factor = 0.02\ncheckpoint_interval = 0\n"
        "threads = 1\n");
}

// Pair k's first particle at the centre of cell (k % 2, (k / 2) % 2, k / 4) of 8 cells of size 8
// (with y_first >= 0: at that y, and x = 2 + 4 k, so that the pair straddles the y boundary), the
// second at r = 1 + gap along -n from it. With shear every particle moves with the mean flow at its
// (wrapped) y plus the set-up velocity.
dem::ParticleState pairs_state(const std::vector<PairSetup>& ps, double shear_rate = 0.0,
                               double y_first = -1.0) {
    constexpr double kL = 16.0;
    dem::ParticleState s;
    s.resize(2 * ps.size());
    for (std::size_t k = 0; k < ps.size(); ++k) {
        const auto& p = ps[k];
        const double nn = std::sqrt(p.n[0] * p.n[0] + p.n[1] * p.n[1] + p.n[2] * p.n[2]);
        const double r = p.gap_over_delta > 0 ? 1.0 + p.gap_over_delta * kDelta : 1.0 - p.overlap;
        const double c[3] = {
            y_first >= 0.0 ? 2.0 + 4.0 * static_cast<double>(k)
                           : 4.0 + 8.0 * static_cast<double>(k % 2),
            y_first >= 0.0 ? y_first : 4.0 + 8.0 * static_cast<double>((k / 2) % 2),
            4.0 + 8.0 * static_cast<double>(k / 4)};
        const std::size_t a = 2 * k, b = a + 1;
        s.x[a] = c[0];
        s.y[a] = c[1];
        s.z[a] = c[2];
        s.x[b] = c[0] - r * p.n[0] / nn;
        s.y[b] = c[1] - r * p.n[1] / nn;
        s.z[b] = c[2] - r * p.n[2] / nn;
        if (s.y[b] < 0.0) s.y[b] += kL;  // the offset is 0 at t = 0
        s.vx[b] = p.v[0];
        s.vy[b] = p.v[1];
        s.vz[b] = p.v[2];
        for (std::size_t q : {a, b}) s.vx[q] += shear_rate * (s.y[q] - 0.5 * kL);
    }
    return s;
}

double gap(const dem::ParticleState& s, std::size_t k, const dem::PeriodicBox& box = {16, 16, 16}) {
    const std::size_t a = 2 * k, b = a + 1;
    double dx = s.x[a] - s.x[b], dy = s.y[a] - s.y[b], dz = s.z[a] - s.z[b];
    box.minimum_image<true>(dx, dy, dz);
    return std::sqrt(dx * dx + dy * dy + dz * dz) - 1.0;
}

std::map<std::uint32_t, dem::PairForce> by_pair(const std::vector<dem::PairForce>& pf) {
    std::map<std::uint32_t, dem::PairForce> m;
    for (const auto& p : pf) m.emplace(p.i / 2, p);
    return m;
}

// The box stress of every snapshot (dem/diagnostics.hpp's box_stats, as the run driver's time
// series): records sigma_xy, which the time series does not carry.
class StressSink : public dem::SnapshotSink {
  public:
    bool wants_pair_forces() const override { return true; }
    void on_snapshot(dem::Phase, double, const dem::ParticleState& s, const dem::BoxGeometry& g,
                     const std::vector<dem::PairForce>* pairs) override {
        const dem::PeriodicBox box{g.L[0], g.L[1], g.L[2], g.shear_rate, g.shear_offset};
        const auto st = dem::box_stats(s, box, dem::pair_virial(*pairs), 0.0);
        sigma_xy.push_back(0.5 * (st.stress[1] + st.stress[3]));
        const auto kin = dem::box_stats(s, box, std::array<double, 9>{}, 0.0);
        sigma_xy_kinetic.push_back(0.5 * (kin.stress[1] + kin.stress[3]));
        pressure.push_back(st.pressure);
        temperature.push_back(st.temperature);
    }
    bool spinup_complete(double) override { return false; }
    std::vector<std::uint8_t> save_state() const override { return {}; }
    void restore_state(const std::vector<std::uint8_t>&) override {}
    std::vector<double> sigma_xy, sigma_xy_kinetic, pressure, temperature;
};

constexpr int kBlocks = 6;

// The averaging time of the two small-box comparisons: 200 time units (the cohesive and the
// sheared 81-particle beds switch between dense and dilute states over tens of time units: at 30
// the means are not yet those of the state mix); BEDWAVE_XV_T_AVERAGE overrides (the longer
// runs of docs/lammps_backend.md).
double average_time() {
    const char* v = std::getenv("BEDWAVE_XV_T_AVERAGE");
    return v ? std::atof(v) : 200.0;
}
// The seed of the small-box comparisons (7, as app_lammps_crossval.cpp); BEDWAVE_XV_SEED
// overrides (independent repeats).
int seed() {
    const char* v = std::getenv("BEDWAVE_XV_SEED");
    return v ? std::atoi(v) : 7;
}

void expect_same_statistic(const char* what, const std::vector<double>& a,
                           const std::vector<double>& b, double floor_rel, std::size_t first) {
    const MeanError ma = block_mean(a, first, kBlocks), mb = block_mean(b, first, kBlocks);
    const double se = std::hypot(ma.error, mb.error);
    std::printf("%-22s native %.6g +- %.2g   lammps %.6g +- %.2g   (%.2f combined errors)\n", what,
                ma.mean, ma.error, mb.mean, mb.error, std::fabs(ma.mean - mb.mean) / se);
    // As app_lammps_crossval.cpp: 4 combined standard errors plus a floor for 6 blocks.
    EXPECT_LE(std::fabs(ma.mean - mb.mean), 4.0 * se + floor_rel * std::fabs(ma.mean)) << what;
}

// One scene on the native engine, then on LAMMPS (one thread, quiet), each with a StressSink.
struct BackendPair {
    StressSink sn, sl;
    dem::DemRunResult nat, lmp;
};
void run_both(Scene s, BackendPair& r) {
    s.dem.threads = 1;
    dem::DemRunIo io;
    io.quiet = true;
    s.dem.backend = "native";
    r.nat = pipeline::run_dem_backend(s, io, &r.sn);
    s.dem.backend = "lammps";
    r.lmp = pipeline::run_dem_backend(s, io, &r.sl);
    ASSERT_EQ(r.nat.timeseries.t.size(), r.lmp.timeseries.t.size());
    ASSERT_EQ(r.sn.sigma_xy.size(), r.sl.sigma_xy.size());
}

// T, U_s and Tr(sigma)/3 of the run driver's time series from snapshot `first` on.
void expect_same_box_statistics(const BackendPair& r, std::size_t first) {
    const auto &a = r.nat.timeseries, &b = r.lmp.timeseries;
    expect_same_statistic("temperature", a.temperature, b.temperature, 0.05, first);
    expect_same_statistic("superficial_velocity", a.superficial_velocity, b.superficial_velocity,
                          0.005, first);
    expect_same_statistic("pressure", a.pressure, b.pressure, 0.05, first);
    std::printf("wall native %.3g s, lammps %.3g s\n", r.nat.wall_s, r.lmp.wall_s);
}

}  // namespace

TEST(LammpsCohesion, PairForcesEqualTheNativeLaw) {
    // One step from the pairs above: every pair inside the cut-off on both backends, with the
    // same force (contact + cohesion + friction), to the table's 1e-4 (3e-4 allowed) plus, for
    // a contact, the dashpot difference of the LAMMPS observers, which see the full-step
    // velocities (native: the half-step ones): gamma_n times the relative velocity gained in
    // half a step, |f| dt / m (1.5 of it allowed). Measured: 1.6e-5 just outside the minimum
    // separation (the table), 2e-3 for the touching pair (the dashpot), < 1e-7 elsewhere.
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    const Scene s = pairs_scene();
    const dem::ParticleState init = pairs_state(pair_setups());
    dem::Engine nat(s, init);
    ASSERT_EQ(nat.state().size(), init.size());
    const double gamma_n = nat.contact().gamma_n;
    nat.step(1, true, true);
    auto lmp = dem::make_lammps_backend(s, init);
    lmp->advance(1, true, true);
    lmp->gather();
    const auto fn = by_pair(nat.pair_forces()), fl = by_pair(lmp->pair_forces());
    EXPECT_EQ(fn.size(), pair_setups().size() - 1);  // all but the one outside the range
    EXPECT_EQ(fl.size(), fn.size());
    for (const auto& [k, pn] : fn) {
        ASSERT_TRUE(fl.count(k)) << "pair " << k << " missing on LAMMPS";
        const auto& pl = fl.at(k);
        EXPECT_EQ(pl.touching, pn.touching) << k;
        const double mag = std::sqrt(pn.f[0] * pn.f[0] + pn.f[1] * pn.f[1] + pn.f[2] * pn.f[2]);
        double diff = 0;
        for (int a = 0; a < 3; ++a) diff += (pl.f[a] - pn.f[a]) * (pl.f[a] - pn.f[a]);
        diff = std::sqrt(diff);
        std::printf("pair %u gap %.3g: |f| native %.6g, |f_lammps - f_native| / |f| = %.2g\n", k,
                    gap(nat.state(), k), mag, diff / mag);
        const double dashpot = pn.touching ? 1.5 * gamma_n * mag * nat.dt() / dem::kMass : 0.0;
        EXPECT_LT(diff, 3e-4 * mag + dashpot) << "pair " << k;
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(pl.l[a], pn.l[a], 1e-12) << k;
    }
}

TEST(LammpsCohesion, PairTrajectoriesEqualNative) {
    // The pairs attract, collide and stick (Bo = 2, e = 0.9): the gaps over 1.5 time units
    // (~6500 steps, 30 LAMMPS segments) on both backends, to 1e-3 delta (8e-9 d_p).
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    const Scene s = pairs_scene();
    const dem::ParticleState init = pairs_state(pair_setups());
    dem::Engine nat(s, init);
    auto lmp = dem::make_lammps_backend(s, init);
    const long long seg = static_cast<long long>(std::llround(0.05 / nat.dt()));
    std::vector<double> worst(pair_setups().size(), 0.0), closest(pair_setups().size(), 1.0);
    for (int k = 0; k < 30; ++k) {
        nat.step(seg, false, false);
        lmp->advance(seg, false, false);
        lmp->gather();
        for (std::size_t p = 0; p < pair_setups().size(); ++p) {
            const double gn = gap(nat.state(), p), gl = gap(lmp->state(), p);
            worst[p] = std::max(worst[p], std::fabs(gn - gl));
            closest[p] = std::min(closest[p], gn);
        }
    }
    for (std::size_t p = 0; p < pair_setups().size(); ++p) {
        const double g0 = gap(init, p);
        std::printf("pair %zu: gap %.3g -> min %.3g, max |gap_lammps - gap_native| = %.3g\n", p, g0,
                    closest[p], worst[p]);
        // Measured: 5e-10 at most (1e-4 delta), the pairs' contacts included.
        EXPECT_LT(worst[p], 1e-3 * kDelta) << "pair " << p;
    }
    // Not vacuous: the pairs inside the range (not the touching one) came into contact.
    for (std::size_t p : {0u, 2u, 3u, 4u, 6u}) EXPECT_LT(closest[p], 0.0) << p;
    EXPECT_GT(closest[7], 100.0 * kDelta);  // outside the range: no force, stays apart
}

TEST(LammpsCohesion, SmallBosBoxStatisticsEqualNative) {
    // The bos scene (Bo = 2) in the 4 x 4 x 6 box of app_lammps_crossval.cpp (phi 0.44, St 55,
    // k_n 2e4 for speed): 10 time units of spin-up, average_time() averaged.
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    Scene s = small_tw_scene(10.0, average_time(), "");
    s.dem.seed = seed();
    s.particles.bond_number = 2.0;
    BackendPair r;
    run_both(s, r);
    expect_same_box_statistics(r, 20);  // the averaging window: after the spin-up
    // The sink's stress is the time series' (the same box_stats on the same pair forces).
    EXPECT_NEAR(r.sl.pressure.back(), r.lmp.timeseries.pressure.back(),
                1e-12 * std::fabs(r.lmp.timeseries.pressure.back()));
}

TEST(LammpsShear, FirstSnapshotFollowsNative) {
    // Same particles, 0.5 time units of shear at du_x/dy = 0.2 (jump 0.8 across y): the two
    // trajectories are still close (docs/lammps_backend.md: T within 2 % unsheared).
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    Scene s = small_tw_scene(0.0, 0.5, "");
    s.box.shear_rate = 0.2;
    BackendPair r;
    run_both(s, r);
    const StressSink &sn = r.sn, &sl = r.sl;
    ASSERT_FALSE(sn.temperature.empty());
    const double un = r.nat.timeseries.superficial_velocity[0],
                 ul = r.lmp.timeseries.superficial_velocity[0];
    std::printf(
        "t 0.5: T %.6g / %.6g, pressure %.6g / %.6g, sigma_xy %.6g / %.6g (kinetic %.6g / "
        "%.6g), U_s %.6g / %.6g\n",
        sn.temperature[0], sl.temperature[0], sn.pressure[0], sl.pressure[0], sn.sigma_xy[0],
        sl.sigma_xy[0], sn.sigma_xy_kinetic[0], sl.sigma_xy_kinetic[0], un, ul);
    EXPECT_NEAR(sl.temperature[0], sn.temperature[0], 0.02 * sn.temperature[0]);
    EXPECT_NEAR(ul, un, 1e-3 * un);
    // The kinetic shear stress (peculiar velocities, Lees-Edwards images): measured 1.2 %
    // apart. A box without the velocity jump, or the lab-frame velocity in the stress, would be
    // off by far more. (The contact part, 99 % of sigma_xy here, is carried by a few contacts
    // whose ~1e-4 overlaps are hypersensitive to the trajectory: 5 % apart at t = 0.5, as the
    // contact pressure is 7 % apart in the unsheared box.)
    EXPECT_NEAR(sl.sigma_xy_kinetic[0], sn.sigma_xy_kinetic[0],
                0.03 * std::fabs(sn.sigma_xy_kinetic[0]));
}

TEST(LammpsShear, SmallShearedBoxStatisticsEqualNative) {
    // The sheared appendix scene (du_x/dy = 0.2) in the 4 x 4 x 6 box (phi 0.44, St 55, k_n 2e4):
    // 10 time units of spin-up, average_time() averaged: T, Tr(sigma)/3, sigma_xy and U_s.
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    Scene s = small_tw_scene(10.0, average_time(), "");
    s.dem.seed = seed();
    s.box.shear_rate = 0.2;
    BackendPair r;
    run_both(s, r);
    expect_same_box_statistics(r, 20);
    expect_same_statistic("sigma_xy", r.sn.sigma_xy, r.sl.sigma_xy, 0.05, 20);
}

TEST(LammpsShear, PairsAcrossTheShearedBoundaryFollowNative) {
    // Lees-Edwards with cohesion: pairs straddling the y boundary of a box sheared at
    // du_x/dy = 0.2 (jump 3.2), each particle on the mean flow (the pair slides at 0.2 in x)
    // plus an approach along the line of centres: they are attracted, collide, slide (friction
    // 0.5) and stick or slide off. Pair 3 does not cross the boundary. The gaps over 1.5 time units
    // on both backends; a missing velocity jump of the ghost images would give a sliding velocity
    // 3.2 too large, a lagging offset a contact shifted by 3.2 dt = 7e-4 (the whole range).
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    const std::vector<PairSetup> ps = {
        {20.0, 0.0, {0, 1, 0}, {0, 0.01, 0}},
        {50.0, 0.0, {0.3, 1, 0.2}, {0, 0.005, 0}},
        {5.0, 0.0, {-0.5, 1, 0}, {0, 0, 0}},
        {10.0, 0.0, {0, 0, 1}, {0, 0, 0.01}},
    };
    Scene s = pairs_scene(8);
    s.box.shear_rate = 0.2;
    // The first particle at y = 0.4, the second across y = 0 (near y = L_y); pair 3 along z
    // crosses nothing but moves with the mean flow at y = 0.4.
    const dem::ParticleState full = pairs_state(ps, 0.2, 0.4);
    dem::Engine nat(s, full);
    auto lmp = dem::make_lammps_backend(s, full);
    // Fine segments (0.005 time units): the sliding collisions last ~0.01.
    const long long seg = static_cast<long long>(std::llround(0.005 / nat.dt()));
    std::vector<double> worst(ps.size(), 0.0), closest(ps.size(), 1.0);
    for (int k = 0; k < 300; ++k) {
        nat.step(seg, false, false);
        lmp->advance(seg, false, false);
        lmp->gather();
        for (std::size_t p = 0; p < ps.size(); ++p) {
            const double gn = gap(nat.state(), p, nat.box()), gl = gap(lmp->state(), p, lmp->box());
            worst[p] = std::max(worst[p], std::fabs(gn - gl) / std::max(std::fabs(gn), kDelta));
            closest[p] = std::min(closest[p], gn);
        }
    }
    EXPECT_NEAR(lmp->box().offset, nat.box().offset, 1e-9);
    // Not vacuous: pairs 0, 2 (across the boundary) and 3 collided; pair 1 was pulled apart by
    // the shear before it touched.
    for (std::size_t p : {0u, 2u, 3u}) EXPECT_LT(closest[p], 0.0) << p;
    for (std::size_t p = 0; p < ps.size(); ++p) {
        std::printf(
            "sheared pair %zu: gap %.3g -> min %.3g, max |gap_lammps - gap_native| / "
            "max(|gap|, delta) = %.3g\n",
            p, gap(full, p), closest[p], worst[p]);
        // Measured: 9e-4 for pair 0 and 7e-5 for pairs 2 and 3 (sliding contacts: the contact
        // arm of the rolling, R on LAMMPS, r/2 native, differs by the overlap), 2e-12 for pair 1.
        EXPECT_LT(worst[p], 3e-3) << "pair " << p;
    }
}

TEST(LammpsShear, HomogeneousShearFlowStatisticsEqualNative) {
    // Lees-Edwards alone: a granular gas in simple shear (no gas, no gravity; phi 0.3, e 0.9,
    // mu 0.1, du_x/dy = 1 in a 6^3 box), whose steady state (viscous heating = collisional
    // cooling) is reached within a few time units and is homogeneous: T, Tr(sigma)/3 and the
    // shear stress sigma_xy after 5 time units, over average_time() / 5 (40).
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    Scene s = parse_scene_string(
        "[scene]\nstages = [\"dem\"]\n[box]\nsize = [6.0, 6.0, 6.0]\nphi_avg = 0.3\n"
        "gravity = 0\nshear_rate = 1.0\n[particles]\nstiffness = 2e4\n[gas]\nenabled = false\n"
        "[dem]\ndt_factor = 0.02\ninitial_temperature = 0.1\nsnapshot_interval = 0.1\n"
        "t_spinup = 5\nt_average = 40\ncheckpoint_interval = 0\nthreads = 1\nseed = 3\n");
    s.dem.t_average = average_time() / 5.0;  // 40 by default
    BackendPair r;
    run_both(s, r);
    const std::size_t w = 50;
    expect_same_statistic("temperature", r.sn.temperature, r.sl.temperature, 0.02, w);
    expect_same_statistic("pressure", r.sn.pressure, r.sl.pressure, 0.02, w);
    expect_same_statistic("sigma_xy", r.sn.sigma_xy, r.sl.sigma_xy, 0.02, w);
    // Not vacuous: the shear stress opposes the flow (momentum flows down the gradient).
    EXPECT_LT(block_mean(r.sn.sigma_xy, w, kBlocks).mean, 0.0);
}

TEST(LammpsShear, GasDrivenParticlesAcrossTheBoundaryEqualNativeToRoundOff) {
    // Lees-Edwards with the gas and gravity, frictionless (mu = 0: no contact arm, the one term
    // in which LAMMPS's law differs from the native one): 16 particles in a 4 x 4 x 6 box
    // sheared at 0.2, thrown across y at |v_y| = 2, held up by the drag on their peculiar
    // velocity, colliding after t ~ 2. The velocities equal the native engine's to round-off
    // (measured 1.2e-12 after the collisions) through 8 Lees-Edwards crossings.
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    Scene s = parse_scene_string(
        "[scene]\nstages = [\"dem\"]\n[box]\nsize = [4.0, 4.0, 6.0]\nphi_avg = 0.0872664626\n"
        "shear_rate = 0.2\n[particles]\nstiffness = 2e4\nfriction = 0\n[gas]\nstokes = 55.0\n"
        "[dem]\ndt_factor = 0.02\ncheckpoint_interval = 0\nthreads = 1\n");
    dem::ParticleState init;
    init.resize(16);
    for (std::size_t q = 0; q < 16; ++q) {
        init.x[q] = 1.0 + 2.0 * static_cast<double>(q % 2);
        init.y[q] = 1.0 + 2.0 * static_cast<double>((q / 2) % 2);
        init.z[q] = 0.75 + 1.5 * static_cast<double>(q / 4);
        init.vy[q] = (q % 2 ? 1.0 : -1.0) * 2.0;
        init.vx[q] = 0.2 * (init.y[q] - 2.0);
    }
    dem::Engine nat(s, init);
    ASSERT_EQ(nat.state().size(), 16u);
    auto lmp = dem::make_lammps_backend(s, init);
    const long long seg = static_cast<long long>(std::llround(0.1 / nat.dt()));
    double worst = 0.0;
    int crossings = 0;
    std::vector<double> y_prev(init.y.begin(), init.y.end());
    for (int k = 0; k < 50; ++k) {
        nat.step(seg, false, false);
        lmp->advance(seg, false, false);
        lmp->gather();
        const auto& a = nat.state();
        const auto& b = lmp->state();
        for (std::size_t q = 0; q < 16; ++q) {
            worst = std::max({worst, std::fabs(a.vx[q] - b.vx[q]), std::fabs(a.vy[q] - b.vy[q]),
                              std::fabs(a.vz[q] - b.vz[q])});
            if (std::fabs(a.y[q] - y_prev[q]) > 2.0) ++crossings;
            y_prev[q] = a.y[q];
        }
        EXPECT_NEAR(lmp->superficial_velocity(), nat.superficial_velocity(), 1e-9) << k;
    }
    std::printf("5 time units, %d crossings of y: max |v_lammps - v_native| = %.3g\n", crossings,
                worst);
    EXPECT_GE(crossings, 8);
    EXPECT_LT(worst, 1e-9);
}
