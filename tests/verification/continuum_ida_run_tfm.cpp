// The tfm stage end to end with the IDA backend: scene -> uniform state + disturbance ->
// nonlinear wave, with the conservation totals and the wave summary; the DEM-profile start;
// input errors naming the key.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "continuum/tfm_run.hpp"
#include "continuum/uniform.hpp"
#include "core/errors.hpp"
#include "core/h5.hpp"
#include "core/scene.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

namespace {

// The isothermal Hopf case (phi 0.44, T 1e-3, L 5; linear growth 0.110, speed 0.663).
Scene hopf_scene() {
    Scene s;
    s.box.phi_avg = 0.44;
    s.box.size = {10.0, 10.0, 5.0};
    s.gas.stokes = 55.0;
    s.tfm.model = "isothermal";
    s.tfm.temperature = 1e-3;
    s.tfm.g0 = "lun-savage";
    s.tfm.cells = 50;
    s.tfm.integrator = "ida";
    s.tfm.rtol = 1e-6;
    s.tfm.atol = 1e-9;
    s.tfm.t_end = 80.0;
    s.tfm.output_interval = 1.0;
    s.tfm.perturbation = 1e-3;
    return s;
}

}  // namespace

TEST(ContinuumRunTfm, UnstableBedGrowsIntoATravellingWave) {
    const Scene s = hopf_scene();
    const TfmRunResult r = run_tfm(s, TfmRunOptions{true, true});
    ASSERT_TRUE(r.completed) << r.failure;
    EXPECT_EQ(r.snapshots.size(), 81u);  // t = 0, 1, ..., 80
    EXPECT_NEAR(r.j0, (55.0 / 18.0) * std::pow(0.56, 4.65), 1e-12);
    // Conservation in every snapshot. Momentum: the disturbance starts at rest, and total drag
    // = weight exactly, so Int phi v stays at round-off (1e-12 leaves room for 8000 steps).
    for (const auto& sn : r.snapshots) {
        EXPECT_NEAR(sn.mass, 0.44 * 5.0, 1e-12) << "t = " << sn.t;
        EXPECT_NEAR(sn.momentum, 0.0, 1e-12) << "t = " << sn.t;
    }
    // A 1e-3 disturbance growing at 0.11 saturates by t ~ 60 into a finite-amplitude wave
    // rising at a speed below the linear phase speed (measured: amplitude 0.38, speed 0.48).
    const WaveSummary& w = r.wave;
    EXPECT_TRUE(w.present);
    EXPECT_EQ(w.mode, 1);
    EXPECT_DOUBLE_EQ(w.wavelength, 5.0);
    EXPECT_GT(w.amplitude, 0.2);
    EXPECT_GT(w.speed, 0.2);
    EXPECT_LT(w.speed, 0.663);
    EXPECT_LT(w.phi_min, 0.44);
    EXPECT_GT(w.phi_plateau, 0.44);
    EXPECT_LT(w.phi_plateau, 0.63);
    EXPECT_GT(r.stats.steps, 100);
    EXPECT_GT(r.wall_s, 0.0);

    // Output: results.h5 /tfm/... and the summary.json fragment.
    const std::string path = ::testing::TempDir() + "/continuum_ida_run_tfm_out.h5";
    {
        H5Out out(path);
        write_tfm_results(out, r);
    }
    H5In in(path);
    EXPECT_EQ(in.shape("/tfm/phi"), (std::vector<std::size_t>{81, 50}));
    EXPECT_DOUBLE_EQ(in.read_2d("/tfm/phi")(80, 7), r.snapshots.back().phi[7]);
    EXPECT_DOUBLE_EQ(in.read_scalar("/tfm/wave/speed"), w.speed);
    EXPECT_EQ(in.read_attribute_string("/tfm", "integrator"), "ida");
    const json::Value js = tfm_summary(r);
    EXPECT_EQ(json::at_path(js, "wave.present").get<bool>(), true);
    EXPECT_DOUBLE_EQ(json::at_path(js, "uniform.superficial_velocity").get<double>(), r.j0);
    EXPECT_EQ(json::at_path(js, "solver.steps").get<std::int64_t>(), r.stats.steps);
}

TEST(ContinuumRunTfm, StableBedLetsTheDisturbanceDecay) {
    // Isothermal at T = 0.1 is linearly stable for every k: no wave may be reported.
    Scene s = hopf_scene();
    s.tfm.temperature = 0.1;
    s.tfm.t_end = 20.0;
    const TfmRunResult r = run_tfm(s, TfmRunOptions{true, true});
    ASSERT_TRUE(r.completed) << r.failure;
    EXPECT_FALSE(r.wave.present);
    EXPECT_LT(r.wave.amplitude, r.initial_amplitude);
}

TEST(ContinuumRunTfm, StartsFromADemProfileRescaledToPhiAvg) {
    const std::string path = ::testing::TempDir() + "/continuum_ida_run_tfm_profile.h5";
    {
        // A DEM-like profile over one period of 18 (36 bins), mean 0.45 (not phi_avg).
        std::vector<double> z(36), phi(36);
        for (int i = 0; i < 36; ++i) {
            z[i] = (i + 0.5) * 0.5;
            phi[i] = 0.45 + 0.1 * std::sin(2 * closures::kPi * z[i] / 18.0);
        }
        H5Out out(path);
        out.write("/dem/profiles/z", z);
        out.write("/dem/profiles/phi", phi);
    }
    Scene s = hopf_scene();
    s.tfm.initial_profile = path;
    const TfmParams p = TfmParams::from_scene(s);
    const FiniteVolume1D fv(p, 40);
    const std::vector<double> u = initial_state(s, fv);
    double mass = 0.0, mx = 0.0;
    int imax = 0;
    for (int i = 0; i < fv.cells(); ++i) {
        mass += u[i * 2] * fv.dz();
        if (u[i * 2] > mx) {
            mx = u[i * 2];
            imax = i;
        }
        EXPECT_EQ(u[i * 2 + 1], 0.0);  // at rest
    }
    EXPECT_NEAR(mass / p.length, 0.44, 1e-12);
    // The shape is kept: the maximum sits a quarter period in (z = L/4 = 1.25 -> cell 10) and
    // the amplitude is rescaled by 0.44/0.45 (up to linear interpolation, |err| < 1e-3).
    EXPECT_NEAR(fv.z(imax), 1.25, fv.dz());
    EXPECT_NEAR(mx, (0.45 + 0.1) * 0.44 / 0.45, 2e-3);

    s.tfm.initial_profile = ::testing::TempDir() + "/does_not_exist.h5";
    try {
        initial_state(s, fv);
        FAIL() << "a missing profile file was accepted";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "tfm.initial_profile");
    }
}

TEST(ContinuumRunTfm, BadChoicesNameTheKey) {
    Scene s = hopf_scene();
    s.tfm.integrator = "euler";
    try {
        run_tfm(s);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "tfm.integrator");
    }
    s = hopf_scene();
    s.tfm.model = "ktgm";
    s.tfm.gas_production = false;  // uniform T0 = 0: nothing to integrate
    try {
        run_tfm(s);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "tfm.gas_production");
    }
}
