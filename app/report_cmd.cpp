#include "app/report_cmd.hpp"

#include <cstdio>

#include "compare/report.hpp"

namespace bedwave::app {

int report_command(const std::string& dir) {
    // InputError (no summary.json) propagates to the command line: exit 2.
    const compare::ReportResult r = compare::write_report(dir);
    std::fprintf(stderr, "bedwave report: wrote %s/report.md and %s/report.html (%zu figures%s)\n",
                 dir.c_str(), dir.c_str(), r.figures.size(),
                 r.gnuplot_found ? "" : "; gnuplot not found on PATH");
    return 0;
}

}  // namespace bedwave::app
