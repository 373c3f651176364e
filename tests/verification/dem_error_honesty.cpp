// Are the DEM's error bars honest (issue 13 item 7)? K = 8 independent realizations (seeds
// differ) of a small travelling-wave scene, each analysed alone: its block-bootstrap standard
// errors (dem/wave_average.cpp) must match the spread of the K means.
//
// Statistic: X = Sum_k (x_k - mean x)^2 / mean_k(sem_k^2). With honest errors X follows
// chi-square with K - 1 = 7 degrees of freedom (the sems are themselves estimates from about
// 10 blocks, which widens X's distribution a little). The band [0.60, 24.3] is the two-sided
// 0.1 % range of chi-square(7): a false-alarm rate of 1e-3 per observable for correct errors
// (the seeds are fixed, so the test is deterministic). A factor-2 underestimate of every error
// would put the expected X at 28, outside the band.
//
// Scene: 10 x 10 x 6, phi 0.44, St 55 from the seeded-wave start, dt_factor 0.04 (25 steps per
// contact), spin-up 60, averaging 80 with snapshots every 0.5: about 10 s per realization on
// one core, two at a time. The same 8 runs, combined as the realizations of one run, also test
// the check that realizations agree within their errors (dem.realization_consistency).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/scene.hpp"
#include "core/statistics.hpp"
#include "dem/observers.hpp"
#include "dem/run.hpp"

namespace {

namespace dem = bedwave::dem;

constexpr int K = 8;

struct One {
    dem::WaveSummary value;
    dem::WaveErrors sem;
    bool lower_bound = false;
    std::unique_ptr<dem::WaveObserver> obs;  // kept to combine the runs as realizations
};

One run_one(const bedwave::Scene& scene, int r) {
    auto obs = std::make_unique<dem::WaveObserver>(scene, r);
    dem::DemRunIo io;
    io.realization = r;
    io.quiet = true;
    (void)dem::run_dem(scene, io, obs.get());
    const dem::WaveResult w = dem::combine_realizations({obs.get()});
    return {w.summary, w.errors.sem, !w.errors.converged, std::move(obs)};
}

double chi2_statistic(const std::vector<double>& x, const std::vector<double>& sem) {
    double m = 0.0, s2 = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
        m += x[k] / static_cast<double>(x.size());
        s2 += sem[k] * sem[k] / static_cast<double>(x.size());
    }
    double ss = 0.0;
    for (double v : x) ss += (v - m) * (v - m);
    return ss / s2;
}

// The 8 independent runs, made once for both tests (about 80 s of 2 cores).
std::string honesty_scene(const std::string& phi_avg) {
    std::string t = R"([scene]
name = "honesty"
stages = ["dem"]
[box]
size = [10.0, 10.0, 6.0]
phi_avg = PHI
[dem]
dt_factor = 0.04
initial_state = "wave"
t_spinup = 60.0
t_average = 80.0
snapshot_interval = 0.5
threads = 1
seed = 101
)";
    t.replace(t.find("PHI"), 3, phi_avg);
    return t;
}

const std::vector<One>& eight_runs() {
    static const std::vector<One> runs = [] {
        const bedwave::Scene scene =
            bedwave::parse_scene_string(honesty_scene("0.44"), {}, "honesty.toml");
        std::vector<One> r(K);
        for (int k = 0; k < K; k += 2) {
            std::thread a([&, k] { r[static_cast<std::size_t>(k)] = run_one(scene, k); });
            r[static_cast<std::size_t>(k + 1)] = run_one(scene, k + 1);
            a.join();
        }
        return r;
    }();
    return runs;
}

}  // namespace

TEST(DemErrorHonesty, SpreadOfIndependentRunsMatchesTheirStandardErrors) {
    const std::vector<One>& runs = eight_runs();
    struct Obs {
        const char* name;
        double dem::WaveSummary::*value;
        double dem::WaveErrors::*sem;
    };
    const Obs table[] = {
        {"speed", &dem::WaveSummary::speed, &dem::WaveErrors::speed},
        {"amplitude", &dem::WaveSummary::amplitude, &dem::WaveErrors::amplitude},
        {"phi_plateau", &dem::WaveSummary::phi_plateau, &dem::WaveErrors::phi_plateau},
        {"box_temperature", &dem::WaveSummary::box_temperature, &dem::WaveErrors::box_temperature},
        {"box_pressure", &dem::WaveSummary::box_pressure, &dem::WaveErrors::box_pressure}};
    for (const auto& ob : table) {
        std::vector<double> x, s;
        for (const auto& r : runs) {
            x.push_back(r.value.*ob.value);
            s.push_back(r.sem.*ob.sem);
        }
        const double X = chi2_statistic(x, s);
        std::string detail;
        for (std::size_t k = 0; k < x.size(); ++k) {
            char buf[64];
            std::snprintf(buf, sizeof buf, " %.4g+-%.2g", x[k], s[k]);
            detail += buf;
        }
        std::printf("%s: X = %.2f (chi-square(7) band [0.60, 24.3]):%s\n", ob.name, X,
                    detail.c_str());
        EXPECT_GT(X, 0.60) << ob.name << detail;
        EXPECT_LT(X, 24.3) << ob.name << detail;
    }
}

// The same 8 runs combined as the realizations of one run: their consistency check
// (dem.realization_consistency) must pass, and each realization's error there (the combined
// bootstrap error scaled by sqrt(N/n_r), or its own phase increments for the speed) must match
// the error the run reported alone. A ninth run at another phi_avg (0.48, a different wave)
// combined with the first must fail it.
TEST(DemErrorHonesty, RealizationsOfOneRunAgreeAndADifferentOneIsCaught) {
    const std::vector<One>& runs = eight_runs();
    std::vector<const dem::WaveObserver*> all;
    for (const auto& r : runs) all.push_back(r.obs.get());
    const dem::WaveResult w = dem::combine_realizations(all);
    ASSERT_EQ(w.errors.realization_values.size(), static_cast<std::size_t>(K));
    ASSERT_EQ(w.errors.realization_sem.size(), static_cast<std::size_t>(K));
    for (const auto& n : dem::kWaveNumbers) {
        std::vector<double> x, s;
        double ratio = 0.0;
        std::string detail;
        for (std::size_t r = 0; r < static_cast<std::size_t>(K); ++r) {
            x.push_back(w.errors.realization_values[r].*n.value);
            s.push_back(w.errors.realization_sem[r].*n.sem);
            ratio += s.back() / (runs[r].sem.*n.sem) / K;
            char buf[96];
            std::snprintf(buf, sizeof buf, " %.4g+-%.2g (alone %.4g+-%.2g)", x.back(), s.back(),
                          runs[r].value.*n.value, runs[r].sem.*n.sem);
            detail += buf;
        }
        const bedwave::stats::Consistency c = bedwave::stats::consistency(x, s);
        std::printf("%s: chi2 %.2f (7 dof), p %.3g, error ratio combined/alone %.2f:%s\n", n.name,
                    c.chi2, c.p_value, ratio, detail.c_str());
        // p >= 1e-3 (the flag's threshold) for correct errors: deterministic seeds.
        EXPECT_GE(c.p_value, bedwave::stats::kConsistencyP) << n.name << detail;
        // The errors alone carry 15 - 25 % each (about 10 blocks); the mean of 8 ratios ~ 8 %.
        EXPECT_GT(ratio, 0.7) << n.name;
        EXPECT_LT(ratio, 1.4) << n.name;
    }
    const One other =
        run_one(bedwave::parse_scene_string(honesty_scene("0.48"), {}, "honesty.toml"), 0);
    const dem::WaveResult mixed = dem::combine_realizations({runs[0].obs.get(), other.obs.get()});
    std::string flagged;
    for (const auto& n : dem::kWaveNumbers) {
        std::vector<double> x, s;
        for (std::size_t r = 0; r < 2; ++r) {
            x.push_back(mixed.errors.realization_values[r].*n.value);
            s.push_back(mixed.errors.realization_sem[r].*n.sem);
        }
        if (bedwave::stats::consistency(x, s).p_value < bedwave::stats::kConsistencyP)
            flagged += std::string(" ") + n.name;
    }
    std::printf("phi_avg 0.44 with 0.48, flagged:%s\n", flagged.c_str());
    EXPECT_NE(flagged.find("box_temperature"), std::string::npos) << flagged;
}
