// A travelling wave found by time integration (IDA, continuum/integrator.hpp) is the BVP's
// wave: integrate the isothermal model from a 5 % disturbance in a box on the unstable side of
// the Hopf point until the wave saturates, use the last snapshot as the guess of the BVP
// (the "subcritical search" workflow of SPEC 4), and compare with the branch from the Hopf
// point at the same wavelength. Ties the BVP and the continuation to the dynamics.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "continuum/continuation.hpp"
#include "continuum/integrator.hpp"
#include "continuum/travelling_wave.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

TEST(TravellingWaveDynamics, SaturatedTimeIntegrationIsTheBvpWave) {
    TfmParams p;
    p.model = TfmModel::Isothermal;
    p.T_iso = 0.01;
    p.phi_avg = 0.44;
    p.ktgm.g0 = closures::G0Kind::CarnahanStarling;
    p.length = 5.0;  // lambda_c = 3.77: unstable, growth rate ~0.02 at k = 2 pi / 5
    const int cells = 64;
    const FiniteVolume1D fv(p, cells);
    std::vector<double> phi(cells), v(cells, 0.0), T;
    for (int i = 0; i < cells; ++i) {
        phi[static_cast<size_t>(i)] =
            0.44 * (1.0 + 0.05 * std::cos(2.0 * closures::kPi * fv.z(i) / p.length));
    }
    auto integ = make_integrator("ida");
    IntegratorOptions io;
    io.t_end = 400.0;
    io.output_interval = 20.0;
    io.rtol = 1e-8;
    io.atol = 1e-10;
    const IntegrationResult r = integ->integrate(fv, fv.pack(phi, v, T), io);
    ASSERT_TRUE(r.completed) << r.failure;
    const Snapshot& last = r.snapshots.back();
    const Snapshot& prev = r.snapshots[r.snapshots.size() - 2];
    auto amplitude = [&](const Snapshot& s) {
        double mx = 0.0, mn = 1.0;
        for (int i = 0; i < cells; ++i) {
            mx = std::max(mx, s.u[static_cast<size_t>(2 * i)]);
            mn = std::min(mn, s.u[static_cast<size_t>(2 * i)]);
        }
        return mx - mn;
    };
    // Saturated: the amplitude changed by < 1e-3 over the last output interval.
    ASSERT_NEAR(amplitude(last), amplitude(prev), 1e-3);

    // Through the profile interface a run_tfm snapshot offers (phi, v; T unused here).
    std::vector<double> phi_l(cells), v_l(cells);
    for (int i = 0; i < cells; ++i) {
        const CellState cs = fv.cell(last.u.data(), i);
        phi_l[static_cast<size_t>(i)] = cs.phi;
        v_l[static_cast<size_t>(i)] = cs.v;
    }
    const TravellingWave guess = wave_from_profiles(p, phi_l, v_l, {}, last.j, 0.57);
    const TravellingWave w = solve_travelling_wave(p, cells, guess.u, guess.j, guess.c);
    ASSERT_TRUE(w.converged) << w.message;
    EXPECT_LT(w.residual, 1e-10);
    // The saturated state is the wave up to the unsaturated remainder (< 1e-3, above).
    EXPECT_NEAR(w.amplitude, amplitude(last), 2e-3);

    // Same wave on the branch from the Hopf point: the continued point nearest lambda = 5,
    // then a fixed-L solve from it. Equal up to the sub-cell phase: max - min of cell values
    // samples the extrema (error ~ dz^2 |phi''| / 8, measured 7e-5 here), and the co-moving
    // discretisation's speed depends on the phase at ~1e-6.
    ContinuationOptions o;
    o.lambda_min = 1.0;
    o.lambda_max = 5.5;
    o.max_points = 40;
    o.compute_stability = false;
    const Branch b = continue_from_hopf(p, cells, o);
    ASSERT_FALSE(b.waves.empty()) << b.stop_reason;
    const TravellingWave* near = &b.waves.front();
    for (const auto& bw : b.waves) {
        if (std::abs(bw.wavelength() - 5.0) < std::abs(near->wavelength() - 5.0)) near = &bw;
    }
    const TravellingWave wb = solve_travelling_wave(p, cells, near->u, near->j, near->c);
    ASSERT_TRUE(wb.converged) << wb.message;
    EXPECT_NEAR(wb.amplitude, w.amplitude, 5e-4);
    EXPECT_NEAR(wb.c, w.c, 1e-5);
    EXPECT_NEAR(wb.j, w.j, 1e-5);
    // And the dynamics moved the wave at that speed: the phase speed of the first Fourier
    // mode over the last interval (lab frame, j-frame consistent: zero net solid momentum).
    auto phase = [&](const Snapshot& s) {
        std::complex<double> c1 = 0.0;
        for (int i = 0; i < cells; ++i) {
            c1 += s.u[static_cast<size_t>(2 * i)] *
                  std::exp(std::complex<double>(0.0, -2.0 * closures::kPi * fv.z(i) / p.length));
        }
        return std::arg(c1);
    };
    double dth = phase(last) - phase(prev);
    const double dt = last.t - prev.t;
    // theta = -k z_w: the wave moves c dt = 20 c ~ 11.4 = 2.3 wavelengths; unwrap with the
    // BVP speed as the reference (any error > half a wavelength per interval would show).
    const double k = 2.0 * closures::kPi / p.length;
    const double expected = -k * w.c * dt;
    dth += 2.0 * closures::kPi * std::round((expected - dth) / (2.0 * closures::kPi));
    EXPECT_NEAR(-dth / (k * dt), w.c, 1e-3);
}
