// Stage "report": the comparison report of this run (report/report.hpp) in ctx.out. It reads
// summary.json and results.h5 back from disk, as `bedwave report DIR` does, so both write the
// same report.
#include <algorithm>
#include <cstdio>

#include "core/errors.hpp"
#include "core/json.hpp"
#include "pipeline/stage_impl.hpp"
#include "report/report.hpp"

namespace bedwave::pipeline {

void stage_report(StageContext& ctx) {
    // The summary on disk must hold every stage so far; the stage loop flushes it only after
    // this stage returns.
    json::write_file((ctx.out / "summary.json").string(), ctx.summary);
    const std::string own = (ctx.out / "results.h5").string();
    // HDF5 refuses a second handle on a file open for writing: close ours while reading.
    ctx.results.close();
    report::ReportResult r;
    try {
        report::ReportOptions opt;
        const auto& f = ctx.scene.report.formats;
        opt.html = std::find(f.begin(), f.end(), "html") != f.end();
        opt.markdown = std::find(f.begin(), f.end(), "md") != f.end();
        opt.png = ctx.scene.report.png;
        r = report::write_report(ctx.out.string(), opt);
    } catch (...) {
        ctx.results.open(own, H5Mode::ReadWrite);
        throw;
    }
    ctx.results.open(own, H5Mode::ReadWrite);
    json::Value rep = json::Value::object();
    for (const auto& fmt : ctx.scene.report.formats)
        rep[fmt == "md" ? "markdown" : fmt] = (ctx.out / ("report." + fmt)).string();
    rep["gnuplot_found"] = r.gnuplot_found;
    rep["figures"] = json::Value::array();
    for (const auto& f : r.figures) rep["figures"].push_back(f);
    // report::check_report_references of the page: empty when every link and figure resolves.
    rep["reference_problems"] = json::Value::array();
    for (const auto& p : r.reference_problems) {
        rep["reference_problems"].push_back(p);
        std::fprintf(stderr, "report: broken reference: %s\n", p.c_str());
    }
    ctx.summary["report"] = std::move(rep);
}

}  // namespace bedwave::pipeline
