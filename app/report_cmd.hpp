// `bedwave report DIR`.
#pragma once

#include <string>

namespace bedwave::app {
// PARTIAL: the comparison report (issue 6) is not implemented yet; this says so and exits 1.
int report_command(const std::string& dir);
}  // namespace bedwave::app
