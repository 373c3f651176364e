#include "core/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace bedwave {

namespace {
bool g_quiet = false;
}

void Progress::set_global_quiet(bool q) {
    g_quiet = q;
}

Progress::Progress(std::string label, double t_end, bool quiet, double min_interval_s)
    : label_(std::move(label)), t_end_(t_end), min_interval_s_(min_interval_s) {
    const char* force = std::getenv("BEDWAVE_PROGRESS");
    const bool forced = force && std::string(force) == "1";
    const bool tty = isatty(STDERR_FILENO) != 0;
    enabled_ = forced || (!quiet && !g_quiet);
    every_tenth_ = enabled_ && !forced && !tty;
    start_ = last_ = std::chrono::steady_clock::now();
}

void Progress::update(double t_sim, const std::string& extra) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (t_start_sim_ < 0) t_start_sim_ = t_sim;
    if (every_tenth_) {
        const double span = t_end_ - t_start_sim_;
        const int tenths = span > 0 ? static_cast<int>(10.0 * (t_sim - t_start_sim_) / span) : 0;
        if (tenths <= tenths_done_ || tenths >= 10) return;  // "done" line ends the stage
        tenths_done_ = tenths;
    } else {
        const double since_last = std::chrono::duration<double>(now - last_).count();
        if (since_last < min_interval_s_) return;
    }
    last_ = now;
    const double wall = std::chrono::duration<double>(now - start_).count();
    const double rate = wall > 0 ? (t_sim - t_start_sim_) / wall : 0.0;
    const double eta = rate > 0 ? (t_end_ - t_sim) / rate : 0.0;
    std::fprintf(stderr, "[%s] t = %.2f / %.2f  rate %.3g t/s  ETA %.0f s  %s\n", label_.c_str(),
                 t_sim, t_end_, rate, eta, extra.c_str());
}

void Progress::finish(const std::string& extra) {
    if (!enabled_) return;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::fprintf(stderr, "[%s] done in %.1f s  %s\n", label_.c_str(), wall, extra.c_str());
}

}  // namespace bedwave
