// `bedwave report DIR`.
#pragma once

#include <string>
#include <vector>

namespace bedwave::app {
// Writes DIR/report.md, DIR/report.html and DIR/figures (report/report.hpp): the run report,
// or the sweep report when DIR is a sweep directory. Returns 0, or 1 when the written page has
// broken references (listed on stderr); InputError (exit 2) if DIR is neither a run directory
// (summary.json) nor a sweep directory.
int report_command(const std::string& dir, const std::vector<std::string>& branches = {});
}  // namespace bedwave::app
