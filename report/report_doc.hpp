// Internal to the report (report/report*.cpp): the document model (sections of paragraphs,
// tables and figures), gnuplot figures, and the Markdown / self-contained HTML renderers.
// Not part of the public API of compare/.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/h5.hpp"
#include "core/json.hpp"
#include "report/report.hpp"

namespace bedwave {
struct Scene;
}

namespace bedwave::report::detail {

namespace fs = std::filesystem;

struct Table {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    // name: the file figures/<name>.csv and the anchor tab-<name> (write_document gives a
    // table without one "table_<k>"); title: the line that opens its collapsed block.
    std::string name = {}, title = {};
    // A headline table stays where it is, open; every other table moves to the section
    // "Tables" at the end, collapsed in a <details> block, and is written as its CSV.
    bool headline = false;
};

struct Block {
    enum class Kind { text, table, figure, link } kind = Kind::text;
    std::string text;  // paragraph; figure name; link label
    Table table;
    std::string target;                    // link: relative path of an existing file or #anchor
    std::string title = {}, caption = {};  // figure: "Figure N. title." and what to see
};

struct Section {
    std::string heading;
    std::vector<Block> blocks;
    void text(std::string t) { blocks.push_back({Block::Kind::text, std::move(t), {}, {}}); }
    void add(Table t) { blocks.push_back({Block::Kind::table, {}, std::move(t), {}}); }
    // A table with its CSV name and its title (see Table).
    void add(Table t, std::string name, std::string title, bool headline = false) {
        t.name = std::move(name);
        t.title = std::move(title);
        t.headline = headline;
        add(std::move(t));
    }
    void figure(std::string name, std::string title = {}, std::string caption = {}) {
        blocks.push_back(
            {Block::Kind::figure, std::move(name), {}, {}, std::move(title), std::move(caption)});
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

// The colour ("lc rgb '#...'") a figure gives its k-th series (0-based) that has no style of
// its own; ten apart, then repeating. Series of one figure keep their colours from panel to
// panel, since each panel counts its own series in the same order.
std::string series_colour(std::size_t k);

struct Series {
    Series(std::string label_, std::vector<double> x_, std::vector<double> y_,
           std::vector<double> err_ = {}, bool lines_ = false)
        : label(std::move(label_)),
          x(std::move(x_)),
          y(std::move(y_)),
          err(std::move(err_)),
          lines(lines_) {}
    std::string label;              // empty: no key entry (a curve the caption explains)
    std::vector<double> x, y, err;  // err empty: no error bars
    bool lines = false;
    std::string style = {};  // extra gnuplot plot options ("lc 2 dt 2"), appended as given
    // With err: a shaded band y +- err under a line, instead of error bars (dense profiles).
    bool band = false;
    // A line without markers even when sparse (a model curve drawn at the DEM's points).
    bool markers = true;
};

// One panel of a stacked figure: its own y axis, the x axis shared with the others.
struct Panel {
    std::string ylabel;
    std::vector<Series> series;
};

struct Figure {
    std::string name, title, xlabel, ylabel;
    std::vector<Series> series;
    // Not empty: panels stacked top to bottom on the shared x axis (gnuplot multiplot);
    // `series` and `ylabel` are then unused.
    std::vector<Panel> panels = {};
    // Not empty: an arrow along +x in the top panel with this label (direction of travel).
    std::string arrow_label = {};
    // [x0, x1] intervals shaded in every panel (the compaction branch of the wave figure).
    std::vector<std::pair<double, double>> shaded = {};
    // y range from the values alone (padded), not the error bars: the viscosity estimates
    // divide by du_z/dz, and their error bars blow up where it vanishes (the plateau).
    bool range_from_values = false;
    bool logscale_x = false;  // (work-precision)
    bool logscale_y = false;
    std::string caption = {};  // printed under the figure when not empty (what the error bars are)
    // Panels: the one panel (index) that shows the key, top right; -1: no key (one series).
    int key_panel = -1;
    // 5 % of the x range added on each side, in every panel of a stacked figure (points at
    // the ends of a sweep, or the first and last time window, keep their error bars in view).
    bool pad_x = false;
};

// "value ± sem" rounded to the error: bedwave::with_error (core/format.hpp), the one helper.

// Data read from results.h5, empty when the path does not exist.
struct H5Reader {
    const H5In* in = nullptr;
    std::vector<double> get(const std::string& p) const;  // rank 2: row-major, flat
    double scalar(const std::string& p) const;            // NaN when absent
    bool has(const std::string& p) const { return in && in->exists(p); }
    std::vector<std::string> list(const std::string& group) const;
};

bool has_data(const Figure& f);

// A summary.json flag: true only for a JSON true (null, a missing key or any other value is
// false). is_true_at: the flag at a dotted path of v (false when v is not an object).
bool is_true(const json::Value* v);
bool is_true_at(const json::Value& v, const std::string& path);

// The numbers of a summary.json array (null: NaN, as summary.json writes a missing number;
// anything else that is not a number: NaN); empty when a is null or not an array.
std::vector<double> numbers(const json::Value* a);

// The realizations of a DEM wave as summary.json's dem.wave.per_realization lists them, in
// order: whether each was averaged, the number of waves in the box it offered, and that number
// per averaging window. Empty when a is null or not an array (summaries before session 10).
struct RealizationState {
    bool used = false;
    std::string mode;                       // as the report prints it
    std::vector<std::string> window_modes;  // likewise
};
std::vector<RealizationState> realization_states(const json::Value* a);

// The CSV text of a table (RFC 4180: a cell with a comma, quote or line break is quoted, its
// quotes doubled), header first.
std::string csv_text(const Table& t);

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
// The tables of a report to the end: every table that is not a headline table moves from its
// section to a last section "Tables" (collapsed there), leaving a link to it in its place;
// every table, headline ones too, gets a unique name and is written as figdir/<name>.csv.
void collect_tables(std::vector<Section>& secs, const fs::path& figdir);
// The tail of every report: collect_tables, the section headings into res, d/report.md and
// d/report.html as the options ask, and the broken-reference check of the written page.
void write_document(const fs::path& d, const std::string& title, std::vector<Section> secs,
                    const FigureSink& sink, const ReportOptions& options, ReportResult& res);

// Error bars of the DEM quantity stored at `path`: its standard error (<path>_sem, the block
// bootstrap of the dem and compare stages) where the file has one; in older files the
// snapshot standard deviation (<path>_std), and the caption then says so.
struct ErrorBars {
    const H5Reader& h5;
    bool used_sem = false, used_std = false;
    std::vector<double> operator()(const std::string& path);
    std::string caption() const;  // "" when no error bars were drawn
};

// ---- the sections of each part (report.cpp, report_tfm.cpp, report_sweep.cpp) -------------
// The verdict (report_headline.cpp, report/headline.hpp): a paragraph and the headline tables.
// scene: the effective scene of the run (for KTGM's linear stability), null when unknown.
void add_headline_section(const json::Value& summary, const Scene* scene,
                          std::vector<Section>& secs);
// The multi-panel wave figure (phi, u_z, T, Tr(sigma)/3 on a shared z axis) and the branch
// figures with KTGM beside the DEM (report_figures.cpp), in sections "The wave" and "KTGM on
// the branches".
void add_wave_section(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                      std::vector<Section>& secs);
void add_branch_section(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                        std::vector<Section>& secs);
// Colour and point style of g0 model k (0-based) and of the DEM branches, shared by the figures.
std::string model_style(std::size_t k);
extern const char* const kDemCompactionStyle;
extern const char* const kDemDilationStyle;
// Two-fluid stages (tfm, stability, continuation, work-precision), only what is present.
void add_tfm_sections(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                      std::vector<Section>& secs);
// The stress analyses (compare.burnett, compare.normal_stresses, compare.tensile and
// /compare/{burnett, normal_stresses, tensile}; report_stresses.cpp), a section for each one
// that applies: the Burnett estimate against sigma_zz - sigma_xx, the normal-stress
// differences (and the shear viscosity of a sheared bed), the tensile strength against Rumpf.
void add_stress_sections(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                         std::vector<Section>& secs);
// Time windows (summary dem.windows, dem.time_windows > 1; report_windows.cpp). The figure:
// speed on top, amplitude, plateau phi and plug fraction below, against each window's mid-time,
// with standard errors, one colour per run (runs: legend and its dem.windows; an empty legend
// for a single run). The table: one row per window. The text: each number's last window
// against its first (z), decided at 3 standard errors.
Figure windows_figure(const std::vector<std::pair<std::string, const json::Value*>>& runs,
                      const std::string& name);
Table windows_table(const json::Value& windows);
std::string windows_drift_text(const json::Value& windows);
// The closed loop (compare.closed_loop in summary.json, /compare/closed_loop in results.h5).
void add_closed_loop_section(const H5Reader& h5, const json::Value& summary, FigureSink& sink,
                             std::vector<Section>& secs);

}  // namespace bedwave::report::detail
