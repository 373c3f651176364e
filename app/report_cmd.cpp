#include "app/report_cmd.hpp"

#include <cstdio>

#include "report/report.hpp"

namespace bedwave::app {

int report_command(const std::string& dir, const std::vector<std::string>& branches) {
    // InputError (no summary.json and not a sweep directory, or a --branches run without a
    // continuation) propagates: exit 2.
    report::ReportOptions opt;
    opt.branches = branches;
    const report::ReportResult r = report::write_report(dir, opt);
    std::fprintf(stderr, "bedwave report: wrote %s/report.md and %s/report.html (%zu figures%s",
                 dir.c_str(), dir.c_str(), r.figures.size(),
                 r.gnuplot_found ? "" : "; gnuplot not found on PATH");
    if (r.points > 0) std::fprintf(stderr, "; sweep of %zu points", r.points);
    std::fprintf(stderr, ")\n");
    // The broken-reference check of the written page (report::check_report_references):
    // a report whose links or figures do not resolve is a failed command.
    for (const auto& p : r.reference_problems)
        std::fprintf(stderr, "bedwave report: broken reference: %s\n", p.c_str());
    return r.reference_problems.empty() ? 0 : 1;
}

}  // namespace bedwave::app
