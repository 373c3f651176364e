// Shared by the LAMMPS backend tests: small scenes and a sink that records what the observers
// would see (box mean velocity, pair counts, snapshot times).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <cstring>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/scene.hpp"
#include "dem/contact_law.hpp"
#include "dem/run.hpp"
#include "dem/snapshot_sink.hpp"

namespace bedwave::lammps_test {

// A 1D-TW scene in a small box: gas (St 55) and gravity on, friction on, k_n 2e4 (a softer
// spring: 3x fewer steps than 2e5, the backends' equivalence does not depend on it).
inline Scene small_tw_scene(double t_spinup, double t_average, const std::string& extra = "") {
    return parse_scene_string(
        "[scene]\nname = \"lammps-small\"\nstages = [\"dem\"]\n"
        "[box]\nsize = [4.0, 4.0, 6.0]\nphi_avg = 0.44\n"
        "[particles]\nstiffness = 2e4\n"
        "[gas]\nstokes = 55.0\n"
        "[dem]\ndt_factor = 0.02\nsnapshot_interval = 0.5\ncheckpoint_interval = 0\n"
        "coupling_dz = 1.5\ninitial_temperature = 0.1\nseed = 7\n"
        "t_spinup = " +
        std::to_string(t_spinup) + "\nt_average = " + std::to_string(t_average) + "\n" + extra);
}

class RecordingSink : public dem::SnapshotSink {
  public:
    bool wants_pair_forces() const override { return true; }
    void on_snapshot(dem::Phase, double t, const dem::ParticleState& s, const dem::BoxGeometry&,
                     const std::vector<dem::PairForce>* pairs) override {
        double m[3] = {0, 0, 0};
        for (std::size_t p = 0; p < s.size(); ++p) {
            m[0] += s.vx[p];
            m[1] += s.vy[p];
            m[2] += s.vz[p];
        }
        const double inv = s.size() ? 1.0 / static_cast<double>(s.size()) : 0.0;
        t_.push_back(t);
        mean_v_.push_back(std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]) * inv);
        pairs_.push_back(pairs ? pairs->size() : 0);
        ok_pairs_ = ok_pairs_ && pairs != nullptr;
        if (pairs) {
            std::set<std::pair<std::uint32_t, std::uint32_t>> seen;
            for (const auto& pf : *pairs) {
                if (!(pf.i < pf.j) || pf.j >= s.size()) ok_pairs_ = false;
                // Each pair once (a periodic image pair counted from both sides would double
                // its contribution to the stress).
                if (!seen.insert({pf.i, pf.j}).second) ++duplicates_;
            }
        }
    }
    bool spinup_complete(double) override { return false; }
    std::vector<std::uint8_t> save_state() const override { return {}; }
    void restore_state(const std::vector<std::uint8_t>&) override {}

    std::vector<double> t_, mean_v_;
    std::vector<std::size_t> pairs_;
    bool ok_pairs_ = true;
    int duplicates_ = 0;
};

// Records every state the driver shows it (snapshots and samples, numbered in order across a
// resume: the count is its checkpointed state), to compare trajectories bit for bit; raises
// SIGTERM at callback stop_at (if raise_stop) to interrupt the run there.
class TrajectorySink : public dem::SnapshotSink {
  public:
    struct Record {
        long long index = 0;
        double t = 0.0;
        std::vector<double> particles;  // x, y, z, vx, vy, vz, wx, wy, wz
        std::vector<double> pairs;      // i, j, f_x, f_y, f_z per pair
    };
    explicit TrajectorySink(long long stop_at = -1, bool raise_stop = true, int samples = 3)
        : stop_at_(stop_at), raise_stop_(raise_stop), samples_(samples) {}
    bool wants_pair_forces() const override { return true; }
    int samples_per_snapshot() const override { return samples_; }  // stops inside intervals
    void on_snapshot(dem::Phase, double t, const dem::ParticleState& s, const dem::BoxGeometry&,
                     const std::vector<dem::PairForce>* pairs) override {
        record(t, s, pairs);
    }
    void on_sample(double t, const dem::ParticleState& s, const dem::BoxGeometry&,
                   const std::vector<dem::PairForce>* pairs) override {
        record(t, s, pairs);
    }
    bool spinup_complete(double) override { return false; }
    std::vector<std::uint8_t> save_state() const override {
        std::vector<std::uint8_t> b(sizeof count_);
        std::memcpy(b.data(), &count_, sizeof count_);
        return b;
    }
    void restore_state(const std::vector<std::uint8_t>& b) override {
        if (b.size() == sizeof count_) std::memcpy(&count_, b.data(), sizeof count_);
    }
    std::vector<Record> records;

  private:
    void record(double t, const dem::ParticleState& s, const std::vector<dem::PairForce>* pairs) {
        Record r;
        r.index = count_++;
        r.t = t;
        for (const auto* v : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz})
            r.particles.insert(r.particles.end(), v->begin(), v->end());
        if (pairs) {
            for (const auto& p : *pairs) {
                r.pairs.insert(r.pairs.end(), {static_cast<double>(p.i), static_cast<double>(p.j),
                                               p.f[0], p.f[1], p.f[2]});
            }
        }
        const long long index = r.index;
        records.push_back(std::move(r));
        if (raise_stop_ && index + 1 == stop_at_) std::raise(SIGTERM);
    }
    long long count_ = 0;
    long long stop_at_;
    bool raise_stop_;
    int samples_;
};

// The largest |a - b| over two records' particles (infinity if they do not line up).
inline double max_difference(const TrajectorySink::Record& a, const TrajectorySink::Record& b) {
    if (a.particles.size() != b.particles.size()) return HUGE_VAL;
    double m = 0.0;
    for (std::size_t k = 0; k < a.particles.size(); ++k)
        m = std::max(m, std::fabs(a.particles[k] - b.particles[k]));
    return m;
}

// The touching pairs (centre distance < 1, minimum image) of a record, by brute force: the
// contact law's range, so the count of pair forces LAMMPS must report.
inline std::size_t touching_pairs(const TrajectorySink::Record& r,
                                  const std::array<double, 3>& box) {
    const std::size_t n = r.particles.size() / 9;
    std::size_t touching = 0;
    for (std::size_t a = 0; a < n; ++a)
        for (std::size_t b = a + 1; b < n; ++b) {
            double d2 = 0.0;
            for (std::size_t k = 0; k < 3; ++k) {
                double d = r.particles[k * n + a] - r.particles[k * n + b];
                d -= box[k] * std::round(d / box[k]);
                d2 += d * d;
            }
            touching += d2 < 1.0 ? 1 : 0;
        }
    return touching;
}

// The records of a resumed run (numbered on from the interrupted one's) against those of the
// continuous run with the same numbers: bit for bit, particles and pair forces.
inline void expect_same_trajectory(const TrajectorySink& continuous, const TrajectorySink& part,
                                   const char* what) {
    ASSERT_FALSE(part.records.empty()) << what;
    for (const auto& r : part.records) {
        ASSERT_LT(static_cast<std::size_t>(r.index), continuous.records.size()) << what;
        const auto& c = continuous.records[static_cast<std::size_t>(r.index)];
        ASSERT_EQ(r.t, c.t) << what << ", record " << r.index;
        EXPECT_EQ(r.particles, c.particles) << what << ", record " << r.index << " (t = " << r.t
                                            << "): max |difference| = " << max_difference(r, c);
        EXPECT_EQ(r.pairs, c.pairs) << what << ", record " << r.index;
    }
}

inline void expect_same_result(const dem::DemRunResult& a, const dem::DemRunResult& b,
                               const char* what) {
    EXPECT_EQ(a.steps, b.steps) << what;
    EXPECT_EQ(a.timeseries.t, b.timeseries.t) << what;
    EXPECT_EQ(a.timeseries.temperature, b.timeseries.temperature) << what;
    EXPECT_EQ(a.timeseries.pressure, b.timeseries.pressure) << what;
    EXPECT_EQ(a.timeseries.superficial_velocity, b.timeseries.superficial_velocity) << what;
    EXPECT_EQ(a.timeseries.superficial_velocity_grid, b.timeseries.superficial_velocity_grid)
        << what;
    EXPECT_EQ(a.box_average.temperature, b.box_average.temperature) << what;
    EXPECT_EQ(a.box_average.pressure, b.box_average.pressure) << what;
    EXPECT_EQ(a.superficial_velocity, b.superficial_velocity) << what;
}

// Mean and standard error of the mean of a correlated series by block averaging (blocks
// longer than the correlation time make the block means nearly independent).
struct MeanError {
    double mean = 0.0, error = 0.0;
};
inline MeanError block_mean(const std::vector<double>& x, std::size_t first, int blocks) {
    const std::size_t n = x.size() - first;
    const std::size_t len = n / static_cast<std::size_t>(blocks);
    std::vector<double> bm;
    for (int b = 0; b < blocks; ++b) {
        double s = 0;
        for (std::size_t k = 0; k < len; ++k) s += x[first + static_cast<std::size_t>(b) * len + k];
        bm.push_back(s / static_cast<double>(len));
    }
    MeanError r;
    r.mean = std::accumulate(bm.begin(), bm.end(), 0.0) / blocks;
    double v = 0;
    for (double m : bm) v += (m - r.mean) * (m - r.mean);
    r.error = std::sqrt(v / (blocks - 1) / blocks);
    return r;
}

}  // namespace bedwave::lammps_test
