// Progress of a long stage on stderr: simulated time, rate and ETA, at most once per
// `min_interval_s` of wall time. Quiet when stderr is not a terminal or with --quiet, unless
// forced (BEDWAVE_PROGRESS=1). Thread-compatible: call update() from one thread.
#pragma once

#include <chrono>
#include <string>

namespace bedwave {

class Progress {
public:
    // label: e.g. "dem"; t_end: simulated time at which the stage ends.
    Progress(std::string label, double t_end, bool quiet = false, double min_interval_s = 2.0);
    void update(double t_sim, const std::string& extra = "");
    void finish(const std::string& extra = "");
    bool enabled() const { return enabled_; }
    // Global switch set by the command line (--quiet).
    static void set_global_quiet(bool q);

private:
    std::string label_;
    double t_end_;
    bool enabled_;
    double min_interval_s_;
    std::chrono::steady_clock::time_point start_, last_;
    double t_start_sim_ = -1.0;
};

}  // namespace bedwave
