// Cross-validation of the DEM backends (issue 7): the same short 1D-TW scene (4 x 4 x 6 box,
// phi 0.44, St 55, gravity, friction) on the native engine and on LAMMPS gives statistically
// equal box temperature, superficial gas velocity and pressure. The two trajectories start from
// the same particles but decorrelate after a few time units (chaos amplifies the O(1e-3)
// differences of the contact arm and of the force re-evaluation at each LAMMPS segment), so
// they are compared as statistics: time means over the window with block-averaged standard
// errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "../unit/app_lammps_test_util.hpp"
#include "dem/observers.hpp"
#include "dem_lammps/lammps_backend.hpp"
#include "pipeline/dem_backend.hpp"

using namespace bedwave;
using namespace bedwave::lammps_test;

namespace {

// Blocks of 5 time units (10 snapshots): longer than the correlation time of T and U_s in this
// box (~1-2 time units: the drag relaxation time St/18 (1-phi)^... ~ 0.3 and the wave period).
constexpr int kBlocks = 6;

void expect_same_statistic(const char* what, const std::vector<double>& a,
                           const std::vector<double>& b, double floor_rel) {
    const MeanError ma = block_mean(a, 0, kBlocks), mb = block_mean(b, 0, kBlocks);
    const double se = std::hypot(ma.error, mb.error);
    std::printf("%-22s native %.6g +- %.2g   lammps %.6g +- %.2g\n", what, ma.mean, ma.error,
                mb.mean, mb.error);
    // 4 combined standard errors (a false alarm below 1e-4 for normal block means), plus a
    // floor for statistics whose block error is underestimated with only 6 blocks.
    EXPECT_LE(std::fabs(ma.mean - mb.mean), 4.0 * se + floor_rel * std::fabs(ma.mean)) << what;
}

}  // namespace

TEST(LammpsCrossValidation, BoxStatisticsEqualNative) {
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    Scene s = small_tw_scene(10.0, 30.0);
    s.dem.threads = 1;
    dem::DemRunIo io;
    io.quiet = true;
    const auto nat = pipeline::run_dem_backend(s, io, nullptr);
    s.dem.backend = "lammps";
    const auto lmp = pipeline::run_dem_backend(s, io, nullptr);
    ASSERT_EQ(nat.timeseries.t.size(), lmp.timeseries.t.size());
    // The averaging window: the time series after the spin-up.
    auto window = [](const std::vector<double>& x) {
        return std::vector<double>(x.begin() + 20, x.end());
    };
    expect_same_statistic("temperature", window(nat.timeseries.temperature),
                          window(lmp.timeseries.temperature), 0.05);
    expect_same_statistic("superficial_velocity", window(nat.timeseries.superficial_velocity),
                          window(lmp.timeseries.superficial_velocity), 0.005);
    expect_same_statistic("superficial_vel_grid", window(nat.timeseries.superficial_velocity_grid),
                          window(lmp.timeseries.superficial_velocity_grid), 0.005);
    expect_same_statistic("pressure", window(nat.timeseries.pressure),
                          window(lmp.timeseries.pressure), 0.05);
    std::printf("wall native %.3g s, lammps %.3g s; particle-steps/s %.3g / %.3g\n", nat.wall_s,
                lmp.wall_s, nat.particle_steps_per_s, lmp.particle_steps_per_s);
}

TEST(LammpsCrossValidation, ElasticGasPressureIsCarnahanStarling) {
    // The pair forces read back from LAMMPS (compute pair/local + property/local) carry the
    // contact part of the box pressure, 2/3 of it here: an elastic frictionless gas (e = 1,
    // mu = 0, no gas, no gravity) at phi 0.25 must give Tr(sigma)/3 / (phi T) = 1 + 4 phi g0_CS
    // (Carnahan-Starling). A pair counted twice or missed, or a wrong force column, moves it by
    // tens of per cent. Statistical error from 10 block means of 150 snapshots each; k_n = 2e5 at
    // T = 1 overlaps ~0.3 % in a collision (softer spheres, lower collisional pressure): 1 %
    // allowance, as in the native test (dem_kinetic_theory.cpp).
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    Scene s = parse_scene_string(
        "[scene]\nstages = [\"dem\"]\n[box]\nsize = [6.0, 6.0, 6.0]\nphi_avg = 0.25\ngravity = 0\n"
        "[particles]\nrestitution = 1.0\nfriction = 0.0\n[gas]\nenabled = false\n"
        "[dem]\nbackend = \"lammps\"\ndt_factor = 0.05\ninitial_temperature = 1.0\n"
        "snapshot_interval = 0.02\nt_spinup = 0.4\nt_average = 30.0\ncheckpoint_interval = 0\n");
    dem::DemRunIo io;
    io.quiet = true;
    const auto r = pipeline::run_dem_backend(s, io, nullptr);
    const double phi = r.box_average.phi;
    std::vector<double> z;
    for (std::size_t k = 20; k < r.timeseries.t.size(); ++k)
        z.push_back(r.timeseries.pressure[k] / (phi * r.timeseries.temperature[k]));
    const MeanError m = block_mean(z, 0, 10);
    const double g0 = (2.0 - phi) / (2.0 * std::pow(1.0 - phi, 3));
    const double expected = 1.0 + 4.0 * phi * g0;
    std::printf("phi %.4f  p/(phi T) = %.4f +- %.4f  CS %.4f (%zu snapshots)\n", phi, m.mean,
                m.error, expected, z.size());
    EXPECT_NEAR(m.mean, expected, 3.0 * m.error + 0.01 * expected);
    // Elastic and frictionless: the temperature stays T0 = 1 up to the spring energy stored
    // in the contacts at a snapshot (< 1 %).
    EXPECT_NEAR(r.timeseries.temperature.back(), 1.0, 0.02);
}

// The documented longer comparison (docs/lammps_backend.md), not run by the suite:
//   test_app_lammps_crossval --gtest_also_run_disabled_tests --gtest_filter=*Long*
// 10 x 10 x 6 box (one clean wave within ~50 time units, SPEC 2.4), phi 0.44, St 55, "wave"
// start, k_n 2e4, spin-up 50, average 100 (BEDWAVE_LONG_T_AVERAGE overrides), both backends
// with the wave observers: wave speed, amplitude, plateau and the co-travelling phi profiles.
TEST(LammpsCrossValidation, DISABLED_LongWaveComparison) {
    if (!dem::lammps_backend_available()) GTEST_SKIP() << "built without LAMMPS";
    const char* tav = std::getenv("BEDWAVE_LONG_T_AVERAGE");
    Scene s = parse_scene_string(
        std::string("[scene]\nstages = [\"dem\"]\n[box]\nsize = [10.0, 10.0, 6.0]\nphi_avg = 0.44\n"
                    "[particles]\nstiffness = 2e4\n[dem]\ninitial_state = \"wave\"\n"
                    "snapshot_interval = 0.5\ncheckpoint_interval = 0\nthreads = 1\n"
                    "t_spinup = 50\nt_average = ") +
        (tav ? tav : "100") + "\n");
    dem::DemRunIo io;
    io.quiet = true;
    dem::WaveObserver on(s, 0);
    const auto rn = pipeline::run_dem_backend(s, io, &on);
    s.dem.backend = "lammps";
    dem::WaveObserver ol(s, 0);
    const auto rl = pipeline::run_dem_backend(s, io, &ol);
    const auto wn = dem::combine_realizations({&on}), wl = dem::combine_realizations({&ol});
    for (const auto* p : {&wn, &wl}) {
        const auto& w = p->summary;
        std::printf(
            "%s: wave present %d speed %.4g amplitude %.4g plateau %.4g min %.4g "
            "waves %d wavelength %.4g\n",
            p == &wn ? "native" : "lammps", w.present, w.speed, w.amplitude, w.phi_plateau,
            w.phi_min, w.waves_in_box, w.wavelength);
    }
    for (const auto* r : {&rn, &rl}) {
        std::printf("%s: T %.4g U_s %.5g U_grid %.5g p %.4g, %.3g particle-steps/s, wall %.1f s\n",
                    r == &rn ? "native" : "lammps", r->box_average.temperature,
                    r->superficial_velocity, r->superficial_velocity_grid, r->box_average.pressure,
                    r->particle_steps_per_s, r->wall_s);
    }
    const auto& pn = wn.profiles.phi.mean;
    const auto& pl = wl.profiles.phi.mean;
    if (pn.size() == pl.size() && !pn.empty()) {
        double d2 = 0, s2 = 0;
        for (std::size_t k = 0; k < pn.size(); ++k) {
            d2 += (pn[k] - pl[k]) * (pn[k] - pl[k]);
            s2 += wn.profiles.phi.std[k] * wn.profiles.phi.std[k];
        }
        std::printf("phi profile: rms difference %.4g, rms snapshot std %.4g (%zu points)\n",
                    std::sqrt(d2 / static_cast<double>(pn.size())),
                    std::sqrt(s2 / static_cast<double>(pn.size())), pn.size());
        for (std::size_t k = 0; k < pn.size(); k += std::max<std::size_t>(1, pn.size() / 20))
            std::printf("  xi %.3f  phi native %.4f  lammps %.4f\n", wn.profiles.z[k], pn[k],
                        pl[k]);
    }
    EXPECT_EQ(wn.summary.waves_in_box, wl.summary.waves_in_box);
}
