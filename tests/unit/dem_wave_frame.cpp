// The travelling-wave frame (SPEC 2.6) on synthetic coarse profiles: speed and profile of a
// translated wave, dominant mode and void count, mode change, automatic spin-up, branches,
// "no wave", and the pooling of realizations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "core/wave_shape.hpp"
#include "dem/wave.hpp"

using namespace bedwave::dem;
using F = CoarseField;

namespace {

constexpr double pi = std::numbers::pi;
constexpr double Lz = 18.0;

CoarseGrid grid18() {
    BoxGeometry b;
    b.L = {10, 10, Lz};
    return make_coarse_grid(1.5, 10, b);
}

constexpr std::uint32_t wave_mask =
    field_bit(F::n) | field_bit(F::phi) | field_bit(F::u_z) | field_bit(F::T);

using Profile1D = std::function<double(double)>;

// A snapshot whose fields are the given functions of z - shift.
CoarseProfile snapshot(const CoarseGrid& g, double shift, const Profile1D& phi,
                       const Profile1D& uz = nullptr, const Profile1D& T = nullptr) {
    auto p = CoarseProfile::zeros(g, wave_mask);
    for (int k = 0; k < g.points; ++k) {
        const double z = g.z(k) - shift;
        p.field(F::phi)[k] = phi(z);
        p.field(F::n)[k] = phi(z) * 6 / pi;
        p.field(F::u_z)[k] = uz ? uz(z) : 0.0;
        p.field(F::T)[k] = T ? T(z) : 0.01;
    }
    return p;
}

// A plug-and-void profile with a harmonic, crest (of the fundamental) at z = 0.
double wave1(double z) {
    return 0.4 + 0.15 * std::cos(2 * pi * z / Lz) + 0.05 * std::cos(4 * pi * z / Lz + 0.3);
}

WaveOptions opts(double window = 50.0) {
    WaveOptions o;
    o.window = window;
    o.snapshot_interval = 0.5;
    return o;
}

}  // namespace

TEST(WaveModes, VoidCountAndSpectrum) {
    const auto g = grid18();
    std::vector<double> phi(static_cast<std::size_t>(g.points));
    auto fill = [&](const Profile1D& f) {
        for (int k = 0; k < g.points; ++k) phi[static_cast<std::size_t>(k)] = f(g.z(k));
    };
    // Two voids 10 % apart in depth are two voids.
    fill([](double z) {
        return 0.4 - 0.2 * std::cos(4 * pi * z / Lz) - 0.02 * std::cos(2 * pi * z / Lz);
    });
    EXPECT_EQ(count_voids(phi), 2);
    const auto c = mode_coefficients(phi, 6);
    EXPECT_NEAR(std::abs(c[1]), 0.1, 1e-12);  // |c_n| is the half-amplitude of mode n
    EXPECT_NEAR(std::abs(c[0]), 0.01, 1e-12);
    // One deep void plus a shallow dip, with the second harmonic dominant in |c_n|.
    fill([](double z) {
        return 0.4 - 0.03 * std::cos(2 * pi * z / Lz) - 0.05 * std::cos(4 * pi * z / Lz);
    });
    EXPECT_EQ(count_voids(phi), 1);
    fill([](double) { return 0.4; });
    EXPECT_EQ(count_voids(phi), 0);
}

TEST(WaveFrame, TranslatedProfileGivesItsSpeedAndProfile) {
    // phi(z, t) = P(z - c t): the phase of c_1 is exactly linear in t (P is band-limited far
    // below the grid's Nyquist mode), so the speed is exact to round-off; the folded mean is P
    // up to the linear interpolation of the fold, |P''| s^2/8 ~ 1.2e-4.
    const auto g = grid18();
    for (double c : {0.36, -0.2}) {
        WaveAnalyzer a(g, wave_mask, opts());
        for (int q = 0; q < 200; ++q) {
            const double t = 100.0 + 0.5 * q;
            a.add(Phase::Average, t, snapshot(g, c * t, wave1));
        }
        const auto r = a.result();
        EXPECT_NEAR(r.summary.speed, c, 1e-10);
        EXPECT_EQ(r.summary.waves_in_box, 1);
        EXPECT_NEAR(r.summary.wavelength, Lz, 1e-12);
        EXPECT_FALSE(r.summary.mode_changed);
        EXPECT_FALSE(r.summary.count_disagrees);
        EXPECT_TRUE(r.summary.present);
        EXPECT_EQ(r.summary.snapshots_used, 200u);
        ASSERT_EQ(r.profiles.z.size(), static_cast<std::size_t>(g.points));
        for (std::size_t m = 0; m < r.profiles.z.size(); ++m) {
            EXPECT_NEAR(r.profiles.phi.mean[m], wave1(r.profiles.z[m]), 3e-4);
            EXPECT_LT(r.profiles.phi.std[m], 3e-4);
        }
        ASSERT_EQ(r.phases.size(), 1u);
        EXPECT_EQ(r.phases[0].size(), 200u);
        // theta = -2 pi z_w / lambda with z_w = c t.
        const auto& p0 = r.phases[0].front();
        EXPECT_NEAR(std::remainder(p0.theta + 2 * pi * c * p0.t / Lz, 2 * pi), 0.0, 1e-10);
        double mx = 0, mn = 1;
        for (double z = 0; z < Lz; z += 0.001) {
            mx = std::max(mx, wave1(z));
            mn = std::min(mn, wave1(z));
        }
        EXPECT_NEAR(r.summary.amplitude, mx - mn, 1e-3);
        EXPECT_NEAR(r.summary.phi_min, mn, 5e-4);
    }
}

TEST(WaveFrame, TwoVoidProfileGivesTwoWavesAndFoldsOntoOneWavelength) {
    const auto g = grid18();
    auto two = [](double z) {
        return 0.4 + 0.15 * std::cos(4 * pi * z / Lz) + 0.01 * std::cos(2 * pi * z / Lz);
    };
    WaveAnalyzer a(g, wave_mask, opts());
    for (int q = 0; q < 100; ++q) a.add(Phase::Average, 0.5 * q, snapshot(g, 0.3 * 0.5 * q, two));
    const auto r = a.result();
    EXPECT_EQ(r.summary.waves_in_box, 2);
    EXPECT_NEAR(r.summary.wavelength, 9.0, 1e-12);
    EXPECT_EQ(r.profiles.z.size(), static_cast<std::size_t>(g.points / 2));
    EXPECT_NEAR(r.summary.speed, 0.3, 1e-10);
    // The fold averages the two copies: the k = 1 part (0.01) cancels.
    for (std::size_t m = 0; m < r.profiles.z.size(); ++m)
        EXPECT_NEAR(r.profiles.phi.mean[m], 0.4 + 0.15 * std::cos(4 * pi * r.profiles.z[m] / Lz),
                    5e-4);
    ASSERT_EQ(r.summary.mode_spectrum.size(), 11u);  // the modes with lambda > dz = 1.5
    EXPECT_NEAR(r.summary.mode_spectrum[1], 0.075, 1e-12);
}

TEST(WaveFrame, VoidCountOverrulesAHarmonicDominatedSpectrum) {
    // One void whose second harmonic is larger in |c_n| than the fundamental.
    const auto g = grid18();
    auto one = [](double z) {
        return 0.4 - 0.03 * std::cos(2 * pi * z / Lz) - 0.05 * std::cos(4 * pi * z / Lz);
    };
    WaveAnalyzer a(g, wave_mask, opts());
    for (int q = 0; q < 100; ++q) a.add(Phase::Average, 0.5 * q, snapshot(g, 0.2 * 0.5 * q, one));
    const auto r = a.result();
    EXPECT_GT(r.summary.mode_spectrum[1], r.summary.mode_spectrum[0]);
    EXPECT_EQ(r.summary.waves_in_box, 1);
    EXPECT_TRUE(r.summary.count_disagrees);
    EXPECT_NEAR(r.summary.speed, 0.2, 1e-10);
}

TEST(WaveFrame, ModeChangeIsReportedAndNotAveragedAcross) {
    // 100 time units with three voids, then 100 with one: the fold uses only the final mode.
    const auto g = grid18();
    auto three = [](double z) { return 0.4 + 0.1 * std::cos(6 * pi * z / Lz); };
    WaveAnalyzer a(g, wave_mask, opts());
    for (int q = 0; q < 400; ++q) {
        const double t = 0.5 * q;
        a.add(Phase::Average, t,
              t < 100 ? snapshot(g, 0.5 * t, three) : snapshot(g, 0.3 * t, wave1));
    }
    const auto w = a.average_windows();
    ASSERT_EQ(w.size(), 4u);
    EXPECT_EQ(w[0].mode, 3);
    EXPECT_EQ(w[3].mode, 1);
    const auto r = a.result();
    EXPECT_TRUE(r.summary.mode_changed);
    EXPECT_EQ(r.summary.waves_in_box, 1);
    EXPECT_EQ(r.summary.snapshots_used, 200u);
    EXPECT_NEAR(r.summary.t_used_begin, 100.0, 1e-12);
    EXPECT_NEAR(r.summary.speed, 0.3, 1e-10);
    for (std::size_t m = 0; m < r.profiles.z.size(); ++m)
        EXPECT_NEAR(r.profiles.phi.mean[m], wave1(r.profiles.z[m]), 3e-4);
}

TEST(WaveFrame, AutomaticSpinupEndsAfterThreeStationaryWindows) {
    // Windows of 5 time units (10 snapshots). The amplitude grows by e^0.5 per window up to
    // t = 20, then stays: comparisons 5/4, 6/5, 7/6 are stationary, so the spin-up ends with
    // the last snapshot of window 7 (t = 39.5), not before.
    const auto g = grid18();
    WaveAnalyzer a(g, wave_mask, opts(5.0));
    for (int q = 0; q < 100; ++q) {
        const double t = 0.5 * q;
        const double amp = 0.01 * std::exp(std::min(t, 20.0) / 10.0);
        a.add(Phase::Spinup, t, snapshot(g, 0.3 * t, [amp](double z) {
                  return 0.4 + amp * std::cos(2 * pi * z / Lz);
              }));
        if (t < 39.25) {
            EXPECT_FALSE(a.spinup_complete()) << t;
        } else {
            EXPECT_TRUE(a.spinup_complete()) << t;
        }
    }
    // A mode switch restarts the count.
    WaveAnalyzer b(g, wave_mask, opts(5.0));
    for (int q = 0; q < 80; ++q) {
        const double t = 0.5 * q;
        const int n = t < 20 ? 2 : 1;
        b.add(Phase::Spinup, t, snapshot(g, 0.3 * t, [n](double z) {
                  return 0.4 + 0.1 * std::cos(2 * pi * n * z / Lz);
              }));
    }
    EXPECT_TRUE(b.spinup_complete());  // windows 4..7 all mode 1
    ASSERT_EQ(b.spinup_windows().size(), 8u);
    EXPECT_EQ(b.spinup_windows()[3].mode, 2);
    EXPECT_EQ(b.spinup_windows()[4].mode, 1);
}

TEST(WaveFrame, BranchesFollowTheSignOfDuDz) {
    // u_z = U sin(2 pi xi/L) on the crest-at-zero wave: du_z/dz = U k cos(k xi) (central
    // differences scale it by sin(kh)/(kh), 1 - 2e-4 here). T = 0.01: the "neither" band is
    // |U k cos| < 0.02 sqrt(T) = 0.002, i.e. |cos| < 0.573.
    const auto g = grid18();
    const double U = 0.01, kw = 2 * pi / Lz;
    WaveAnalyzer a(g, wave_mask, opts());
    for (int q = 0; q < 50; ++q) {
        const double t = 0.5 * q;
        a.add(Phase::Average, t,
              snapshot(g, 0.36 * t, wave1, [&](double z) { return U * std::sin(kw * z); }));
    }
    const auto r = a.result();
    const double h = r.profiles.z[1] - r.profiles.z[0];
    const double cd = std::sin(kw * h) / (kw * h);
    int counts[3] = {0, 0, 0};
    for (std::size_t m = 0; m < r.profiles.z.size(); ++m) {
        const double d = U * kw * cd * std::cos(kw * r.profiles.z[m]);
        EXPECT_NEAR(r.profiles.dudz.mean[m], d, 1e-6);
        EXPECT_NEAR(r.profiles.dudz_over_sqrtT.mean[m], d / 0.1, 1e-5);
        if (std::abs(std::abs(d) - 0.002) < 1e-5) continue;  // too close to the threshold
        const int expect = std::abs(d) < 0.002 ? 0 : (d < 0 ? -1 : 1);
        EXPECT_EQ(r.profiles.branch[m], expect) << r.profiles.z[m];
        ++counts[expect + 1];
    }
    EXPECT_GT(counts[0], 10);
    EXPECT_GT(counts[1], 10);
    EXPECT_GT(counts[2], 10);
}

TEST(WaveFrame, NoiseWithoutAWaveIsNotAWave) {
    // Independent noise of std 0.02 per point: the mean's max - min (~0.01 for 200 snapshots)
    // stays far below 3 * 0.02.
    const auto g = grid18();
    std::mt19937_64 rng(3);
    std::normal_distribution<double> noise(0.0, 0.02);
    WaveAnalyzer a(g, wave_mask, opts());
    for (int q = 0; q < 200; ++q) {
        auto p = snapshot(g, 0.0, [](double) { return 0.44; });
        for (double& v : p.field(F::phi)) v += noise(rng);
        a.add(Phase::Average, 0.5 * q, p);
    }
    const auto r = a.result();
    EXPECT_FALSE(r.summary.present);
    EXPECT_LT(r.summary.amplitude, 0.03);
}

// A pattern that stands still (the amps set's 6 box at phi_avg 0.54 froze with two voids in it)
// is not a travelling wave: it travelled 0 wavelengths, and dem.t_average = "auto" does not hold
// its speed (zero within its error) to a relative target it can never meet, so that such a run
// stops on its amplitude and plateau instead of running to t_average_max. A wave that moves is
// judged as before, its speed included. The threshold is half a wavelength in the window
// (kMinTravelledWavelengths), resolved beyond two standard errors.
TEST(WaveFrame, APatternThatStandsStillDoesNotTravel) {
    const auto g = grid18();
    std::mt19937_64 rng(5);
    std::normal_distribution<double> noise(0.0, 0.01), jitter(0.0, 0.05);
    const int S = 400;  // 199.5 time units
    auto run = [&](double c) {
        WaveAnalyzer a(g, wave_mask, opts());
        for (int q = 0; q < S; ++q) {
            const double t = 0.5 * q;
            auto p = snapshot(g, c * t + jitter(rng), wave1);
            for (double& v : p.field(F::phi)) v += noise(rng);
            for (double& v : p.field(F::T)) v += 0.01 * noise(rng);  // a box T that fluctuates
            a.add(Phase::Average, t, p);
        }
        return a.result();
    };
    auto rel = [](double sem, double v) { return sem / std::abs(v); };
    const auto rest = run(0.0);
    ASSERT_TRUE(rest.summary.present);
    ASSERT_GE(rest.errors.blocks, kMinResampleBlocks);
    const WaveTravel tr = wave_travel(rest);
    EXPECT_DOUBLE_EQ(tr.duration, 0.5 * (S - 1));
    EXPECT_LT(tr.wavelengths + 2.0 * tr.wavelengths_sem, kMinTravelledWavelengths);
    EXPECT_FALSE(tr.travelling);
    // Its speed's relative error is far above any target; amplitude and plateau are resolved.
    const double target = 0.01;
    EXPECT_GT(rel(rest.errors.sem.speed, rest.summary.speed), 1.0);
    EXPECT_LT(rel(rest.errors.sem.amplitude, rest.summary.amplitude), target);
    EXPECT_LT(rel(rest.errors.sem.phi_plateau, rest.summary.phi_plateau), target);
    EXPECT_TRUE(averaging_target_met(rest, target));

    // A wave at 0.36 travels 0.36 * 199.5 / 18 = 3.99 wavelengths; its speed is held: a target
    // just below its relative error is not met.
    const auto moving = run(0.36);
    const WaveTravel tm = wave_travel(moving);
    EXPECT_NEAR(tm.wavelengths, 0.36 * 0.5 * (S - 1) / Lz, 1e-3);
    EXPECT_NEAR(tm.wavelengths_sem, moving.errors.sem.speed * 0.5 * (S - 1) / Lz, 1e-15);
    EXPECT_TRUE(tm.travelling);
    const double rs = rel(moving.errors.sem.speed, moving.summary.speed);
    EXPECT_FALSE(averaging_target_met(moving, 0.99 * rs));
    // ... and one above every headline number's relative error is.
    const double all = std::max({rs, rel(moving.errors.sem.amplitude, moving.summary.amplitude),
                                 rel(moving.errors.sem.phi_plateau, moving.summary.phi_plateau)});
    EXPECT_TRUE(averaging_target_met(moving, 1.01 * all));

    // Slow waves either side of the threshold: 0.3 and 0.7 wavelengths in the window.
    EXPECT_FALSE(wave_travel(run(0.3 * Lz / (0.5 * (S - 1)))).travelling);
    EXPECT_TRUE(wave_travel(run(0.7 * Lz / (0.5 * (S - 1)))).travelling);
}

TEST(WaveFrame, RealizationsArePooledEachWithItsOwnPhase) {
    // Two realizations of the same wave with different phases and opposite offsets +-0.01:
    // the pooled mean is the wave and the pooled std is 0.01 sqrt(N/(N-1)). A third
    // realization with two voids is excluded.
    const auto g = grid18();
    WaveAnalyzer a(g, wave_mask, opts()), b(g, wave_mask, opts()), c(g, wave_mask, opts());
    const int S = 100;
    for (int q = 0; q < S; ++q) {
        const double t = 0.5 * q;
        a.add(Phase::Average, t,
              snapshot(g, 0.3 * t + 2.0, [](double z) { return wave1(z) + 0.01; }));
        b.add(Phase::Average, t,
              snapshot(g, 0.3 * t + 11.0, [](double z) { return wave1(z) - 0.01; }));
        c.add(Phase::Average, t, snapshot(g, 0.3 * t, [](double z) {
                  return 0.4 + 0.15 * std::cos(4 * pi * z / Lz);
              }));
    }
    const auto r = combine_wave_results({&a, &b, &c});
    EXPECT_EQ(r.summary.realizations_used, 2);
    EXPECT_EQ(r.summary.realizations_excluded, 1);
    // What each realization showed (summary dem.wave.per_realization): one wave in every
    // window of a and b, averaged; two in every window of c, not averaged.
    ASSERT_EQ(r.summary.per_realization.size(), 3u);
    for (std::size_t q = 0; q < 3; ++q) {
        SCOPED_TRACE(q);
        const auto& pr = r.summary.per_realization[q];
        const int mode = q < 2 ? 1 : 2;
        EXPECT_EQ(pr.mode, mode);
        EXPECT_EQ(pr.used, q < 2);
        EXPECT_EQ(pr.snapshots, static_cast<std::size_t>(S));
        ASSERT_FALSE(pr.window_modes.empty());
        ASSERT_EQ(pr.window_t_begin.size(), pr.window_modes.size());
        for (int m : pr.window_modes) EXPECT_EQ(m, mode);
        EXPECT_DOUBLE_EQ(pr.window_t_begin.front(), 0.0);
    }
    EXPECT_EQ(r.summary.snapshots_used, 2u * S);
    EXPECT_EQ(r.phases.size(), 2u);
    EXPECT_NEAR(r.summary.speed, 0.3, 1e-10);
    const double n = 2.0 * S;
    for (std::size_t m = 0; m < r.profiles.z.size(); ++m) {
        EXPECT_NEAR(r.profiles.phi.mean[m], wave1(r.profiles.z[m]), 3e-4);
        EXPECT_NEAR(r.profiles.phi.std[m], 0.01 * std::sqrt(n / (n - 1)), 2e-4);
    }
}

TEST(WaveFrame, ATieOfStatesGoesToTheOneWithMoreSnapshots) {
    // Two realizations in two states (bos at Bo = 1): x holds one void for three windows of
    // 50 time units, then two in its last window, so it offers only that window (100
    // snapshots of two voids); y holds one void throughout (400 snapshots). One realization
    // each: the tie goes to the state with more snapshots, y's, not to the first seen.
    const auto g = grid18();
    WaveAnalyzer x(g, wave_mask, opts()), y(g, wave_mask, opts());
    const int S = 400;
    auto two = [](double z) { return 0.4 + 0.15 * std::cos(4 * pi * z / Lz); };
    for (int q = 0; q < S; ++q) {
        const double t = 0.5 * q;
        if (q < 300) {
            x.add(Phase::Average, t, snapshot(g, 0.3 * t + 2.0, wave1));
        } else {
            x.add(Phase::Average, t, snapshot(g, 0.3 * t, two));
        }
        y.add(Phase::Average, t, snapshot(g, 0.3 * t + 7.0, wave1));
    }
    const auto r = combine_wave_results({&x, &y});
    EXPECT_EQ(r.summary.waves_in_box, 1);
    EXPECT_EQ(r.summary.realizations_used, 1);
    EXPECT_EQ(r.summary.realizations_excluded, 1);
    EXPECT_EQ(r.summary.snapshots_used, static_cast<std::size_t>(S));
    ASSERT_EQ(r.summary.per_realization.size(), 2u);
    EXPECT_EQ(r.summary.per_realization[0].mode, 2);
    EXPECT_FALSE(r.summary.per_realization[0].used);
    EXPECT_EQ(r.summary.per_realization[0].snapshots, 100u);
    EXPECT_EQ(r.summary.per_realization[0].window_modes, (std::vector<int>{1, 1, 1, 2}));
    EXPECT_TRUE(r.summary.per_realization[1].used);
    EXPECT_NEAR(r.summary.speed, 0.3, 1e-10);
}

// The plug fraction (dem.wave.plug_fraction): the share of the wavelength where the profile,
// linear between its points, exceeds the threshold. phi = 0.4 + 0.3 cos(2 pi z / L) exceeds
// 0.55 where cos > 1/2, a third of the wavelength; linear interpolation misplaces each crossing
// by O(h^2 phi''/phi'), below 1e-4 of the wavelength at 120 points. The number moves
// continuously when the profile shifts by a fraction of a point (a count of points would jump
// by 1/n), and all-above / all-below give 1 / 0.
TEST(WaveShape, PlugFractionIsTheContinuousShareAboveTheThreshold) {
    const int n = 120;
    auto profile = [&](double shift) {
        std::vector<double> phi(n);
        for (int i = 0; i < n; ++i)
            phi[i] = 0.4 + 0.3 * std::cos(2.0 * std::numbers::pi * (i + shift) / n);
        return phi;
    };
    EXPECT_NEAR(bedwave::fraction_above(profile(0.0), 0.55), 1.0 / 3.0, 1e-4);
    double lo = 1.0, hi = 0.0;
    for (double shift = 0.0; shift < 1.0; shift += 0.1) {
        const double f = bedwave::fraction_above(profile(shift), 0.55);
        lo = std::min(lo, f);
        hi = std::max(hi, f);
    }
    EXPECT_LT(hi - lo, 1e-4);  // a point count would change by 1/120 = 0.0083 here
    EXPECT_GT(hi - lo, 0.0);   // but it is not blind to the shift either
    EXPECT_EQ(bedwave::fraction_above(std::vector<double>(8, 0.6), 0.55), 1.0);
    EXPECT_EQ(bedwave::fraction_above(std::vector<double>(8, 0.5), 0.55), 0.0);
    // One point above, its neighbours at 0.5 and 0.6: a triangle of base 2 h and height 0.05
    // above 0.55 crosses it half-way to each neighbour: one interval in eight.
    // (0.6 - 0.55 and 0.5 - 0.55 are not exact in binary: 1e-12.)
    EXPECT_NEAR(
        bedwave::fraction_above(std::vector<double>{0.6, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5}, 0.55),
        1.0 / 8.0, 1e-12);
    EXPECT_TRUE(std::isnan(bedwave::fraction_above(std::vector<double>{}, 0.55)));
}
