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

}  // namespace bedwave::pipeline
