// `bedwave report DIR`.
#pragma once

#include <string>

namespace bedwave::app {
// Writes DIR/report.md, DIR/report.html and DIR/figures (compare/report.hpp). Returns 0;
// InputError (exit 2) if DIR has no summary.json.
int report_command(const std::string& dir);
}  // namespace bedwave::app
