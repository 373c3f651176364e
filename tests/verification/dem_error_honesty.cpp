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
// one core, two at a time.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <thread>
#include <vector>

#include "core/scene.hpp"
#include "dem/observers.hpp"
#include "dem/run.hpp"

namespace {

namespace dem = bedwave::dem;

constexpr int K = 8;

struct One {
    dem::WaveSummary value;
    dem::WaveErrors sem;
    bool lower_bound = false;
};

One run_one(const bedwave::Scene& scene, int r) {
    dem::WaveObserver obs(scene, r);
    dem::DemRunIo io;
    io.realization = r;
    io.quiet = true;
    (void)dem::run_dem(scene, io, &obs);
    const dem::WaveResult w = dem::combine_realizations({&obs});
    return {w.summary, w.errors.sem, !w.errors.converged};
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

}  // namespace

TEST(DemErrorHonesty, SpreadOfIndependentRunsMatchesTheirStandardErrors) {
    const bedwave::Scene scene = bedwave::parse_scene_string(R"([scene]
name = "honesty"
stages = ["dem"]
[box]
size = [10.0, 10.0, 6.0]
phi_avg = 0.44
[dem]
dt_factor = 0.04
initial_state = "wave"
t_spinup = 60.0
t_average = 80.0
snapshot_interval = 0.5
threads = 1
seed = 101
)",
                                                             {}, "honesty.toml");
    std::vector<One> runs(K);
    for (int k = 0; k < K; k += 2) {
        std::thread a([&, k] { runs[static_cast<std::size_t>(k)] = run_one(scene, k); });
        runs[static_cast<std::size_t>(k + 1)] = run_one(scene, k + 1);
        a.join();
    }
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
