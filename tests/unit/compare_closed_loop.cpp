// The closed loop (compare/closed_loop.hpp) on a "DEM" wave that is the two-fluid model's own
// travelling wave (a small-amplitude wave of the branch from the Hopf point of ktgm,
// Lun-Savage, phi_avg 0.30): the plain-KTGM run started from it must keep it (L1 distance ~ 0,
// same speed, same amplitude), the flux check must find the lab frame and the mixture flux of
// the wave, and a profile given in the wave frame must be recognised. Plus the phase-aligned
// L1 distance, and the mapping of fits onto closure sets.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "compare/closed_loop.hpp"
#include "continuum/continuation.hpp"
#include "continuum/stability.hpp"

using namespace bedwave;
using namespace bedwave::compare;

namespace {

continuum::TfmParams ktgm030() {
    continuum::TfmParams p;
    p.model = continuum::TfmModel::Ktgm;
    p.phi_avg = 0.30;
    p.stokes = 55.0;
    p.ktgm.restitution = 0.9;
    p.ktgm.g0 = closures::G0Kind::LunSavage;
    return p;
}

constexpr int kCells = 48;

// The first wave of the Hopf branch (cached: a BVP solve and continuation step, < 1 s).
const continuum::TravellingWave& tfm_wave(double* lambda_c) {
    static continuum::TravellingWave w;
    static double lc = 0.0;
    if (w.u.empty()) {
        continuum::ContinuationOptions o;
        o.lambda_min = 1.0;
        o.lambda_max = 100.0;
        o.max_points = 1;
        o.initial_amplitude = 0.03;
        o.compute_stability = false;
        const continuum::Branch b = continuum::continue_from_hopf(ktgm030(), kCells, o);
        EXPECT_EQ(b.waves.size(), 1u) << b.stop_reason;
        if (!b.waves.empty()) w = b.waves.front();
        lc = b.lambda_critical.value_or(0.0);
    }
    if (lambda_c) *lambda_c = lc;
    return w;
}

DemWave dem_from(const continuum::TravellingWave& w, bool wave_frame) {
    DemWave d;
    d.z = w.z();
    d.phi = w.phi();
    d.u_z = w.v();
    if (wave_frame)
        for (double& u : d.u_z) u -= w.c;
    d.T = w.T();
    d.present = true;
    d.speed = w.c;
    d.amplitude = w.amplitude;
    d.phi_plateau = w.phi_plateau;
    d.phi_min = w.phi_min;
    d.wavelength = w.wavelength();
    d.superficial_velocity = w.j;
    return d;
}

ClosedLoopOptions short_options() {
    ClosedLoopOptions o;
    o.cells = kCells;  // the wave's own grid: the start is the BVP solution itself
    o.t_end = 20.0;
    o.output_interval = 0.5;
    o.rtol = 1e-7;
    o.atol = 1e-10;
    o.run_disturbance = false;
    return o;
}

}  // namespace

TEST(ClosedLoop, AlignedL1FindsTheShift) {
    const int n = 64;
    const double L = 10.0, h = L / n;
    std::vector<double> ref, phi;
    const double s = 2.3;  // not a multiple of h/8: the minimum is between scan points
    for (int i = 0; i < n; ++i) {
        const double z = (i + 0.5) * h;
        ref.push_back(0.4 + 0.1 * std::cos(2 * M_PI * z / L));
        phi.push_back(0.4 + 0.1 * std::cos(2 * M_PI * (z - s) / L));
    }
    double shift = 0.0;
    const double d = aligned_l1_distance(phi, ref, L, &shift);
    // Residual: the scan step h/8 (shift error <= h/16, L1 <= (2/pi) 0.1 (2 pi/L) h/16) plus
    // the linear interpolation of the reference (~0.1 (2 pi h/L)^2 / 8).
    EXPECT_LT(d, 2e-3);
    EXPECT_NEAR(shift, s, h / 8.0);
    // Unshifted comparison of two different profiles is not ~0.
    std::vector<double> flat(n, 0.4);
    EXPECT_GT(aligned_l1_distance(flat, ref, L), 0.05);
}

TEST(ClosedLoop, OwnTravellingWaveIsReproducedByPlainKtgm) {
    double lambda_c = 0.0;
    const auto& w = tfm_wave(&lambda_c);
    ASSERT_TRUE(w.converged);
    ASSERT_GT(w.amplitude, 0.02);
    const DemWave dem = dem_from(w, false);
    const auto sets = closure_sets(nullptr, {"lun-savage"}, short_options());
    ASSERT_EQ(sets.size(), 1u);
    EXPECT_EQ(sets[0].name, "ktgm_lun-savage");
    const ClosedLoopResult r = run_closed_loop(ktgm030(), dem, sets, short_options());
    ASSERT_EQ(r.sets.size(), 1u);
    const ClosureSetResult& s = r.sets[0];
    // Flux check: lab frame (the BVP fixes mean(phi v) = 0), j of the constraint = the wave's j.
    EXPECT_EQ(r.flux.dem_velocity_frame, "lab");
    EXPECT_NEAR(r.flux.velocity_shift, 0.0, 1e-10);
    EXPECT_NEAR(r.flux.relative_difference, 0.0, 1e-9);
    // Stability of the uniform state: the set's Hopf point is the branch's.
    ASSERT_TRUE(s.lambda_critical.has_value());
    EXPECT_NEAR(*s.lambda_critical, lambda_c, 1e-6 * lambda_c);
    EXPECT_EQ(s.predicts_instability, s.growth_at_lambda > 0.0);
    ASSERT_EQ(s.runs.size(), 1u);
    const ClosedLoopRun& run = s.runs[0];
    ASSERT_TRUE(run.completed) << run.failure;
    // The wave is a steady state in its frame: after t = 20 it has moved c t and kept its
    // shape. L1 tolerance: the BVP residual is 1e-10, the time integration's error at rtol
    // 1e-7 and the slow drift of a wave that is not exactly on the box's branch are far below
    // 1 % of the amplitude.
    EXPECT_LT(run.l1, 0.01 * w.amplitude);
    EXPECT_TRUE(run.wave.present);
    EXPECT_NEAR(run.wave.speed, w.c, 0.01 * std::abs(w.c));
    EXPECT_NEAR(run.wave.amplitude, w.amplitude, 0.02 * w.amplitude);
}

TEST(ClosedLoop, WaveFrameVelocitiesAreRecognised) {
    const auto& w = tfm_wave(nullptr);
    ASSERT_TRUE(w.converged);
    const DemWave dem = dem_from(w, true);  // u_z - c
    ClosedLoopOptions o = short_options();
    o.run_dem_profile = false;  // the state on the grid is what is tested
    const ClosedLoopResult r = run_closed_loop(ktgm030(), dem, {}, o);
    EXPECT_EQ(r.flux.dem_velocity_frame, "wave (c added)");
    EXPECT_NEAR(r.flux.dem_mean_solids_flux, -w.c * 0.30, 1e-6);
    const auto v = w.v();
    for (int i = 0; i < kCells; ++i) EXPECT_NEAR(r.dem_v[i], v[i], 1e-9) << i;
    EXPECT_NEAR(r.flux.j_constraint, w.j, 1e-9 * std::abs(w.j));
}

TEST(ClosedLoop, FitsMapOntoClosureSets) {
    CompareResult cmp;
    ModelComparison mc, md;
    mc.ktgm.g0_model = md.ktgm.g0_model = "lun-savage";
    FitResult f;
    f.converged = true;
    f.params = {0.5, 0.1};
    mc.fit_pressure = f;
    f.params = {-0.2, 0.03};
    md.fit_pressure = f;
    f.params = {1.2, 0.0};
    mc.fit_mu_b = f;
    FitResult bad;
    bad.converged = false;
    bad.params = {9.0, 9.0};
    md.fit_mu_s = bad;
    cmp.compaction.models.push_back(mc);
    cmp.dilation.models.push_back(md);
    PhiMaxFit pm;
    pm.g0_model = "lun-savage";
    pm.phi_max = 0.612;
    pm.fit.converged = true;
    cmp.phi_max_all.push_back(pm);
    const auto sets = closure_sets(&cmp, {"lun-savage"}, ClosedLoopOptions{});
    ASSERT_EQ(sets.size(), 3u);
    EXPECT_EQ(sets[1].name, "phi_max_lun-savage");
    EXPECT_DOUBLE_EQ(sets[1].phi_max, 0.612);
    const ClosureSet& rate = sets[2];
    EXPECT_EQ(rate.name, "rate_lun-savage");
    ASSERT_TRUE(rate.correction.has_value());
    const auto& c = *rate.correction;
    EXPECT_DOUBLE_EQ(c.pressure.compaction.a, 0.5);
    EXPECT_DOUBLE_EQ(c.pressure.compaction.b, 0.1);
    EXPECT_DOUBLE_EQ(c.pressure.dilation.a, -0.2);
    EXPECT_DOUBLE_EQ(c.bulk.compaction.a, 1.2);
    EXPECT_DOUBLE_EQ(c.bulk.dilation.a, 0.0);   // no dilation mu_b estimate
    EXPECT_DOUBLE_EQ(c.shear.dilation.a, 0.0);  // not converged: left out
    EXPECT_NE(rate.note.find("mu_s dilation"), std::string::npos) << rate.note;
    EXPECT_NE(rate.note.find("mu_s compaction"), std::string::npos) << rate.note;
}

TEST(ClosedLoop, StressSlopeFlagsAntiDissipativeRateCorrections) {
    // Sigma = p_s F_p(r) - lambda_v v_z. A pressure rising with the dilation rate (a_d > 0)
    // adds p_s a_d / sqrt(T) to dSigma/dv_z on r > 0: ill-posed there once that exceeds
    // lambda_v; the same coefficient on the compaction branch (F rising with |r| for r < 0)
    // only adds dissipation.
    const auto& w = tfm_wave(nullptr);
    ASSERT_TRUE(w.converged);
    ClosedLoopOptions o = short_options();
    o.run_dem_profile = false;
    std::vector<ClosureSet> sets = closure_sets(nullptr, {"lun-savage"}, o);
    ClosureSet dil = sets[0], comp = sets[0];
    dil.name = "rate_dilation";
    comp.name = "rate_compaction";
    continuum::ClosureCorrection cd, cc;
    cd.pressure.dilation = {20.0, 0.0};
    cc.pressure.compaction = {20.0, 0.0};
    dil.correction = cd;
    comp.correction = cc;
    sets.push_back(dil);
    sets.push_back(comp);
    const ClosedLoopResult r = run_closed_loop(ktgm030(), dem_from(w, false), sets, o);
    ASSERT_EQ(r.sets.size(), 3u);
    EXPECT_TRUE(r.sets[0].well_posed);
    EXPECT_FALSE(r.sets[1].well_posed);
    EXPECT_GT(r.sets[1].ill_posed_r_min, 0.0);
    EXPECT_DOUBLE_EQ(r.sets[1].ill_posed_r_max, 3.0);
    EXPECT_TRUE(r.sets[2].well_posed);
    // And the uniform-state growth rate is that of the plain set (F(0) = 1, F'(0) = 0).
    EXPECT_DOUBLE_EQ(r.sets[1].growth_at_lambda, r.sets[0].growth_at_lambda);
}

// The closed loop's cost bound is in integrator steps, not wall seconds (issue 13: results must
// not depend on the machine): a budget of 20 steps stops the same run at the same t, twice,
// and says so.
TEST(ClosedLoop, StepBudgetStopsTheRunTheSameWayEveryTime) {
    const auto& w = tfm_wave(nullptr);
    ASSERT_TRUE(w.converged);
    const DemWave dem = dem_from(w, false);
    ClosedLoopOptions o = short_options();
    o.max_total_steps = 20;
    const auto sets = closure_sets(nullptr, {"lun-savage"}, o);
    const ClosedLoopResult a = run_closed_loop(ktgm030(), dem, sets, o);
    const ClosedLoopResult b = run_closed_loop(ktgm030(), dem, sets, o);
    const ClosedLoopRun& ra = a.sets.at(0).runs.at(0);
    const ClosedLoopRun& rb = b.sets.at(0).runs.at(0);
    EXPECT_NE(ra.failure.find("step budget of 20 IDA steps"), std::string::npos) << ra.failure;
    EXPECT_LT(ra.t_reached, o.t_end);
    EXPECT_EQ(ra.t_reached, rb.t_reached);
    EXPECT_EQ(ra.steps, rb.steps);
}
