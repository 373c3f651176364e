// Internal to the report (report/report*.cpp): the document model (sections of paragraphs,
// tables and figures), gnuplot figures, and the Markdown / self-contained HTML renderers.
// Not part of the public API of compare/.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "report/report.hpp"
#include "core/h5.hpp"
#include "core/json.hpp"

namespace bedwave::report::detail {

namespace fs = std::filesystem;

struct Table {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
};

struct Block {
    enum class Kind { text, table, figure, link } kind = Kind::text;
    std::string text;  // paragraph; figure name; link label
    Table table;
    std::string target;  // link: relative path of an existing file (HTML href, Markdown link)
};

struct Section {
    std::string heading;
    std::vector<Block> blocks;
    void text(std::string t) { blocks.push_back({Block::Kind::text, std::move(t), {}, {}}); }
    void add(Table t) { blocks.push_back({Block::Kind::table, {}, std::move(t), {}}); }
    void figure(std::string name) {
        blocks.push_back({Block::Kind::figure, std::move(name), {}, {}});
    }
    void link(std::string label, std::string target) {
        blocks.push_back({Block::Kind::link, std::move(label), {}, std::move(target)});
    }
};

// A JSON scalar as table text (numbers rounded(x, 4), null "n/a").
std::string value_text(const json::Value& v);
// Nested objects as dotted keys, one row each.
void flatten(const json::Value& v, const std::string& prefix, Table& t);
// Number member (NaN when missing or null): core/json.hpp.
using json::number_at;

struct Series {
    Series(std::string label_, std::vector<double> x_, std::vector<double> y_,
           std::vector<double> err_ = {}, bool lines_ = false)
        : label(std::move(label_)), x(std::move(x_)), y(std::move(y_)), err(std::move(err_)),
          lines(lines_) {}
    std::string label;
    std::vector<double> x, y, err;  // err empty: no error bars
    bool lines = false;
    std::string style = {};  // extra gnuplot plot options ("lc 2 dt 2"), appended as given
};

struct Figure {
    std::string name, title, xlabel, ylabel;
    std::vector<Series> series;
    // y range from the values alone (padded), not the error bars: the viscosity estimates
    // divide by du_z/dz, and their error bars blow up where it vanishes (the plateau).
    bool range_from_values = false;
    bool logscale_x = false;  // (work-precision)
    bool logscale_y = false;
    std::string caption = {};  // printed under the figure when not empty (what the error bars are)
};

// "value ± sem" with the value rounded to the last digit of its error (the sem to one
// significant digit, two when that digit is 1): 0.40912, 0.0023 -> "0.409 ± 0.002". Without a
// finite positive sem: rounded(value, 4).
std::string with_error(double value, double sem);

// Data read from results.h5, empty when the path does not exist.
struct H5Reader {
    const H5In* in = nullptr;
    std::vector<double> get(const std::string& p) const;  // rank 2: row-major, flat
    double scalar(const std::string& p) const;  // NaN when absent
    bool has(const std::string& p) const { return in && in->exists(p); }
    std::vector<std::string> list(const std::string& group) const;
};

bool has_data(const Figure& f);

// Draws figures into DIR/figures and records them (ReportResult::figures).
struct FigureSink {
    fs::path figdir;
    std::string png_terminal;  // empty: no PNG
    bool gnuplot_found = false;
    ReportResult* result = nullptr;
    // Draws f (when it has data) and appends "title:" + the figure to s; a note instead when
    // gnuplot is missing or failed. Returns true if the figure was drawn.
    bool add(Section& s, const Figure& f);
};
// A sink for directory d (creates d/figures when gnuplot is there).
FigureSink make_sink(const fs::path& d, bool png, ReportResult* result);

std::string render_md(const std::string& title, const std::vector<Section>& secs);
// Figures are inlined from figdir/<name>.svg with their element ids made unique per figure.
std::string render_html(const std::string& title, const std::vector<Section>& secs,
                        const fs::path& figdir);
void write_text(const fs::path& p, const std::string& s);
// The tail of every report: the section headings into res, d/report.md and d/report.html as
// the options ask, and the broken-reference check of the written page.
void write_document(const fs::path& d, const std::string& title, const std::vector<Section>& secs,
                    const FigureSink& sink, const ReportOptions& options, ReportResult& res);

// ---- the sections of each part (report.cpp, report_tfm.cpp, report_sweep.cpp) -------------
// Two-fluid stages (tfm, stability, continuation, work-precision), only what is present.
void add_tfm_sections(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                      std::vector<Section>& secs);
// The closed loop (compare.closed_loop in summary.json, /compare/closed_loop in results.h5).
void add_closed_loop_section(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                             std::vector<Section>& secs);

}  // namespace bedwave::report::detail
