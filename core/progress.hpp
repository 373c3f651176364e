// Progress of a long stage on stderr: simulated time, rate and ETA.
// - stderr a terminal: a line at most once per `min_interval_s` of wall time;
// - stderr not a terminal (CI logs, files): a line at every further 10 % of the stage, so a log
//   shows progress without flooding;
// - --quiet (or quiet = true): nothing. BEDWAVE_PROGRESS=1 forces the terminal mode.
// Thread-compatible: call update() from one thread.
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
    bool every_tenth_ = false;  // not a terminal: one line per 10 % of the stage
    int tenths_done_ = 0;
    double min_interval_s_;
    std::chrono::steady_clock::time_point start_, last_;
    double t_start_sim_ = -1.0;
};

}  // namespace bedwave
