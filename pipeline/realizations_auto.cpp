#include "pipeline/realizations_auto.hpp"

#include <algorithm>

namespace bedwave::pipeline {

RealizationsChoice choose_realizations(const Scene& scene, unsigned cores, int mpi_ranks) {
    RealizationsChoice c;
    const long long n = scene.derived.particles;
    const std::string size = std::to_string(n) + " particles";
    if (mpi_ranks > 1) {
        c.realizations = std::min(mpi_ranks, kMaxAutoRealizations);
        c.reason = std::to_string(c.realizations) + " realizations, one per MPI rank";
        return c;
    }
    if (scene.dem.backend != "native") {
        c.reason = "1 realization: dem.backend = \"" + scene.dem.backend +
                   "\" runs its realizations one after the other";
        return c;
    }
    if (cores < 2) {
        c.reason = "1 realization: one core";
        return c;
    }
    if (n >= kThreadsPayParticles) {
        c.reason = "1 realization on " + std::to_string(cores) + " threads: at " + size +
                   " threads pay (>= " + std::to_string(kThreadsPayParticles) + ")";
        return c;
    }
    c.realizations = std::min(static_cast<int>(cores), kMaxAutoRealizations);
    c.jobs = c.realizations;
    c.one_thread = true;
    c.reason = std::to_string(c.realizations) + " realizations side by side on " +
               std::to_string(cores) + " cores, one thread each: at " + size +
               " threads do not pay (below " + std::to_string(kThreadsPayParticles) +
               "), realizations do";
    return c;
}

RealizationsChoice resolve_sweep_realizations(std::vector<SweepPoint>& points, unsigned cores,
                                              int mpi_ranks) {
    RealizationsChoice sweep;
    sweep.realizations = 0;
    // The reasons in order of first appearance, each once; the points that run one thread each
    // share one reason per (realizations, jobs), with the range of their particle counts (a
    // sweep of box sizes said it once per size).
    struct Reason {
        bool grouped = false;  // a one-thread group: its text is written from the fields below
        std::string text;      // otherwise the point's own reason
        int realizations = 0, jobs = 0;
        long long fewest = 0, most = 0;
    };
    std::vector<Reason> reasons;
    for (SweepPoint& p : points) {
        Scene& s = p.scene;
        if (!s.dem.realizations_auto || !s.scene.has_stage("dem")) continue;
        RealizationsChoice c;
        if (mpi_ranks > 1) {
            c.reason = "1 realization: under mpirun each sweep point runs on one rank";
        } else {
            c = choose_realizations(s, cores, 1);
        }
        s.dem.realizations = c.realizations;
        s.dem.realizations_auto = false;
        if (c.one_thread) s.dem.threads = 1;
        sweep.realizations = std::max(sweep.realizations, c.realizations);
        sweep.jobs = std::max(sweep.jobs, c.jobs);
        sweep.one_thread = sweep.one_thread || c.one_thread;
        const long long n = s.derived.particles;
        const auto same = [&](const Reason& r) {
            return c.one_thread ? r.grouped && r.realizations == c.realizations && r.jobs == c.jobs
                                : !r.grouped && r.text == c.reason;
        };
        if (auto it = std::find_if(reasons.begin(), reasons.end(), same); it != reasons.end()) {
            it->fewest = std::min(it->fewest, n);
            it->most = std::max(it->most, n);
        } else {
            reasons.push_back({c.one_thread, c.one_thread ? std::string() : c.reason,
                               c.realizations, c.jobs, n, n});
        }
    }
    for (const Reason& r : reasons) {
        std::string text = r.text;
        if (r.grouped) {
            // Said as it runs in a sweep: the points side by side, not the realizations.
            const std::string count =
                r.fewest == r.most ? std::to_string(r.most)
                                   : std::to_string(r.fewest) + " - " + std::to_string(r.most);
            text = std::to_string(r.realizations) +
                   " realizations per point, one after the other on one thread, and " +
                   std::to_string(r.jobs) + " points side by side on " + std::to_string(cores) +
                   " cores: at " + count + " particles threads do not pay (below " +
                   std::to_string(kThreadsPayParticles) + "), realizations do";
        }
        sweep.reason += (sweep.reason.empty() ? "" : "; ") + text;
    }
    return sweep;
}

namespace {

// The threads the engine gives one DEM piece alone on `cores` cores (dem/engine.cpp setup:
// dem.threads, or for 0 at least kAutoParticlesPerThread = 1000 particles per thread).
long long dem_threads_alone(const Scene& s, unsigned cores) {
    if (s.dem.threads > 0) return s.dem.threads;
    return std::max<long long>(1, std::min<long long>(cores, s.derived.particles / 1000));
}

}  // namespace

JobsChoice choose_jobs(const std::vector<SweepPoint>& points, unsigned cores) {
    JobsChoice c;
    if (points.empty()) return c;
    const bool sweep = points.size() > 1;
    const Scene& first = points.front().scene;
    const long long pieces = sweep ? static_cast<long long>(points.size())
                                   : (first.scene.has_stage("dem") ? first.dem.realizations : 1);
    const std::string what = sweep ? "sweep points" : "realizations";
    if (pieces < 2) {
        c.reason = "one piece of work";
        return c;
    }
    if (cores < 2) {
        c.reason = "one core";
        return c;
    }
    for (const SweepPoint& p : points) {
        const Scene& s = p.scene;
        if (!s.scene.has_stage("dem")) continue;
        if (s.dem.backend != "native") {
            c.reason =
                "dem.backend = \"" + s.dem.backend + "\": the " + what + " one after the other";
            return c;
        }
        if (const long long t = dem_threads_alone(s, cores); t > 1) {
            c.reason = "the " + what + " one after the other: at " +
                       std::to_string(s.derived.particles) + " particles each uses " +
                       std::to_string(t) + " threads";
            return c;
        }
    }
    c.jobs = static_cast<int>(std::min<long long>(pieces, cores));
    c.reason = std::to_string(c.jobs) + " " + what + " side by side on " + std::to_string(cores) +
               " cores (each DEM on one thread, where two threads do not pay; --jobs 1 runs "
               "them one after the other, with the same numbers)";
    return c;
}

}  // namespace bedwave::pipeline
