#include "report/report_doc.hpp"
#include "core/format.hpp"
#include "report/gnuplot.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include "core/errors.hpp"

namespace bedwave::report {

std::string html_escape(const std::string& s) {
    std::string o;
    o.reserve(s.size());
    for (char c : s) {
        switch (c) {
            case '&':
                o += "&amp;";
                break;
            case '<':
                o += "&lt;";
                break;
            case '>':
                o += "&gt;";
                break;
            case '"':
                o += "&quot;";
                break;
            case '\'':
                o += "&#39;";
                break;
            default:
                o += c;
        }
    }
    return o;
}

}  // namespace bedwave::report

namespace bedwave::report::detail {

std::string value_text(const json::Value& v) {
    if (v.is_number())
        return v.is_number_integer() ? std::to_string(v.get<std::int64_t>())
                                     : rounded(v.get<double>(), 4);
    if (v.is_string()) return v.get<std::string>();
    if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
    if (v.is_null()) return "n/a";
    if (v.is_array()) {  // [0.0921, 0.0132] -> "0.0921, 0.0132"; ["dem", "compare"] -> "dem,
                         // compare"
        std::string o;
        for (const auto& x : v) {
            if (!o.empty()) o += ", ";
            o += x.is_object() || x.is_array() ? json::dump(x, 0) : value_text(x);
        }
        return o;
    }
    return json::dump(v, 0);
}

void flatten(const json::Value& v, const std::string& prefix, Table& t) {
    for (const auto& [k, m] : v.items()) {
        const std::string key = prefix.empty() ? k : prefix + "." + k;
        if (m.is_object()) {
            flatten(m, key, t);
        } else {
            t.rows.push_back({key, value_text(m)});
        }
    }
}

std::vector<double> H5Reader::get(const std::string& p) const {
    if (!in || !in->is_dataset(p)) return {};
    if (in->shape(p).size() == 2) return in->read_2d(p).data;  // row-major, flat
    return in->read(p);
}

double H5Reader::scalar(const std::string& p) const {
    const auto v = get(p);
    return v.size() == 1 ? v[0] : std::nan("");
}

std::vector<std::string> H5Reader::list(const std::string& group) const {
    return in && in->is_group(group) ? in->list(group) : std::vector<std::string>{};
}

std::vector<double> numbers(const json::Value* a) {
    std::vector<double> v;
    if (a && a->is_array())
        for (const auto& x : *a)
            v.push_back(x.is_number() || x.is_null() ? json::number_or_nan(x) : std::nan(""));
    return v;
}

bool is_true(const json::Value* v) {
    return v && v->is_boolean() && v->get<bool>();
}

bool is_true_at(const json::Value& v, const std::string& path) {
    return is_true(json::find_path(v, path));  // nullptr when v is not an object
}

std::vector<RealizationState> realization_states(const json::Value* a) {
    std::vector<RealizationState> out;
    if (!a || !a->is_array()) return out;
    for (const auto& o : *a) {
        RealizationState& r = out.emplace_back();
        r.used = is_true(json::find(o, "used"));
        r.mode = rounded(json::number_at(o, "mode"), 3);
        if (const json::Value* w = json::find(o, "window_modes"); w && w->is_array())
            for (const auto& m : *w) r.window_modes.push_back(m.dump());
    }
    return out;
}

bool has_data(const Figure& f) {
    for (const auto& s : f.series)
        if (!s.x.empty() && s.x.size() == s.y.size()) return true;
    for (const auto& p : f.panels)
        for (const auto& s : p.series)
            if (!s.x.empty() && s.x.size() == s.y.size()) return true;
    return false;
}

std::string csv_text(const Table& t) {
    auto cell = [](const std::string& c) {
        if (c.find_first_of(",\"\n\r") == std::string::npos) return c;
        std::string q = "\"";
        for (char ch : c) {
            if (ch == '"') q += '"';
            q += ch;
        }
        q += '"';
        return q;
    };
    std::string o;
    auto line = [&](const std::vector<std::string>& r) {
        for (std::size_t i = 0; i < r.size(); ++i) {
            if (i) o += ',';
            o += cell(r[i]);
        }
        o += '\n';
    };
    line(t.header);
    for (const auto& r : t.rows) line(r);
    return o;
}

namespace {}  // namespace

std::string series_colour(std::size_t k) {
    // Ten colours told apart in print and by most colour vision (Okabe-Ito's eight less its
    // yellow, then three darker ones), so that a sweep of up to ten points needs no repeat.
    static const char* const colours[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00",
                                          "#56b4e9", "#000000", "#8c564b", "#6a3d9a", "#808000"};
    std::string s = "lc rgb '";
    s += colours[k % (sizeof colours / sizeof colours[0])];
    s += "'";
    return s;
}

namespace {

// [lo, hi] of the finite y values of the series, padded by 20 % of the span; false if none.
bool value_range(const std::vector<Series>& series, double& lo, double& hi) {
    lo = INFINITY;
    hi = -INFINITY;
    for (const auto& s : series)
        for (double y : s.y)
            if (std::isfinite(y)) {
                lo = std::min(lo, y);
                hi = std::max(hi, y);
            }
    if (!(lo <= hi)) return false;
    const double pad = 0.2 * std::max(hi - lo, 1e-12 + 1e-3 * std::fabs(hi));
    lo -= pad;
    hi += pad;
    return true;
}

std::string gp_quoted(std::string s) {
    for (char& c : s)
        if (c == '\'') c = '`';
    return "'" + s + "'";
}

// Appends the series' data to dat (one gnuplot index block per drawable series, numbered from
// *block on) and returns the plot command for them ("" when none is drawable).
std::string plot_command(std::ostream& dat, const std::string& name,
                         const std::vector<Series>& series, bool log_x, bool log_y, int* block) {
    std::ostringstream plot;
    bool first = true;
    std::size_t unstyled = 0;  // the series without a style, in order: series_colour(k)
    for (const auto& s : series) {
        const std::string style = s.style.empty() ? series_colour(unstyled++) : s.style;
        if (s.x.empty() || s.x.size() != s.y.size()) continue;
        dat << "# " << s.label << "\n";
        const bool errs = s.err.size() == s.x.size();
        // A line must follow x (the /compare points need not be sorted in phi).
        std::vector<std::size_t> order(s.x.size());
        std::iota(order.begin(), order.end(), std::size_t{0});
        if (s.lines || s.band)
            std::stable_sort(order.begin(), order.end(),
                             [&](std::size_t a, std::size_t b) { return s.x[a] < s.x[b]; });
        std::size_t written = 0;
        for (std::size_t i : order) {
            // gnuplot would draw NaN as a gap; a skipped point says the same thing.
            if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
            if ((log_x && s.x[i] <= 0.0) || (log_y && s.y[i] <= 0.0)) continue;
            dat << s.x[i] << ' ' << s.y[i];
            if (errs) dat << ' ' << (std::isfinite(s.err[i]) ? s.err[i] : 0.0);
            dat << '\n';
            ++written;
        }
        // gnuplot refuses an empty index block: a series with no drawable point is left out
        // (its comment line starts no block, so the numbering stays right).
        if (written == 0) continue;
        dat << "\n\n";
        const std::string title = s.label.empty() ? " notitle" : " title " + gp_quoted(s.label);
        const std::string src = "'" + name + ".dat' index " + std::to_string(*block);
        plot << (first ? "plot " : ", \\\n     ");
        first = false;
        if (errs && s.band) {
            // The band first (no key entry), then the line over it with the series' style.
            plot << src << " using 1:($2-$3):($2+$3) with filledcurves fs transparent solid 0.3 "
                 << "noborder " << style << " notitle, \\\n     " << src
                 << " using 1:2 with lines lw 2 " << style << title;
        } else {
            plot << src
                 // A sparse line (a few sweep points, a short branch) gets markers at its points.
                 << (errs ? " using 1:2:3 with yerrorbars"
                          : (s.lines ? (written < 20 && s.markers ? " using 1:2 with linespoints"
                                                                  : " using 1:2 with lines")
                                     : " using 1:2 with points"))
                 << (s.lines && !errs && style.find("lw ") == std::string::npos ? " lw 2" : "")
                 << " " << style << title;
        }
        ++*block;
    }
    return plot.str();
}

// Writes figures/<name>.dat (one gnuplot index block per series), <name>.gp, and runs gnuplot
// for <name>.svg and (png_terminal not empty) <name>.png. Returns false if gnuplot failed.
bool draw(const fs::path& figdir, const Figure& f, const std::string& png_terminal) {
    std::ofstream dat(figdir / (f.name + ".dat"));
    int block = 0;
    std::ostringstream body;  // what both terminals draw
    int width = 720, height = 540;
    if (f.panels.empty()) {
        const std::string plot =
            plot_command(dat, f.name, f.series, f.logscale_x, f.logscale_y, &block);
        // No title in the picture: the caption under it names the figure (as in a paper).
        body << "set xlabel " << gp_quoted(f.xlabel) << " noenhanced\nset ylabel "
             << gp_quoted(f.ylabel) << " noenhanced\n";
        if (f.logscale_x) body << "set logscale x\nset format x '%g'\n";
        if (f.logscale_y) body << "set logscale y\nset format y '%g'\n";
        double lo = 0.0, hi = 0.0;
        if (f.range_from_values && value_range(f.series, lo, hi))
            body << "set yrange [" << lo << ":" << hi << "]\n";
        if (f.pad_x) body << "set offsets graph 0.05, graph 0.05, 0, 0\n";
        body << plot << "\n";
    } else {
        // Stacked panels on one x axis: tick labels and the x label on the bottom panel only,
        // fixed left and right margins so that the y axes line up.
        const int n = static_cast<int>(f.panels.size());
        height = 100 + 170 * n;
        const double top = 1.0 - 60.0 / height, bottom = 60.0 / height;
        const double h = (top - bottom) / n;
        body << "set multiplot\nunset key\n"
             << "set lmargin at screen 0.15\nset rmargin at screen 0.97\n";
        for (std::size_t r = 0; r < f.shaded.size(); ++r)
            body << "set object " << r + 10 << " rect from first " << f.shaded[r].first
                 << ", graph 0 to first " << f.shaded[r].second
                 << ", graph 1 behind fc rgb '#f6e7d7' fs solid 1.0 noborder\n";
        for (int k = 0; k < n; ++k) {
            const Panel& p = f.panels[static_cast<std::size_t>(k)];
            const std::string plot = plot_command(dat, f.name, p.series, false, false, &block);
            body << "set tmargin at screen " << top - k * h << "\nset bmargin at screen "
                 << top - (k + 1) * h + 0.012 << "\n"
                 << "set ylabel " << gp_quoted(p.ylabel) << " noenhanced\n";
            if (k + 1 < n) {
                body << "set format x ''\nunset xlabel\n";
            } else {
                body << "set format x '% h'\nset xlabel " << gp_quoted(f.xlabel) << " noenhanced\n";
            }
            if (k == 0 && !f.arrow_label.empty()) {
                body << "set arrow 1 from graph 0.04, graph 1.06 to graph 0.22, graph 1.06 "
                        "head filled size graph 0.02,20 lw 2 front\n"
                     << "set label 1 " << gp_quoted(f.arrow_label)
                     << " at graph 0.24, graph 1.06 left front noenhanced\n";
            } else {
                body << "unset arrow 1\nunset label 1\n";
            }
            // pad_x: 5 % of the x range on each side in every panel (the shared x axis).
            const char* xo = f.pad_x ? "graph 0.05, graph 0.05" : "0, 0";
            if (f.key_panel < 0) {
                if (f.pad_x) body << "set offsets " << xo << ", 0, 0\n";
            } else {
                if (k == f.key_panel) {
                    // Headroom above the data for the key, so that the opaque box hides none
                    // of the points or curves (it hid the T peak of the sweep profiles, and
                    // the plug start's speeds in the windows figure): about 17 px a line plus
                    // 30 px for the box, its gap and a marker's radius, as a share of this
                    // panel's height in pixels.
                    int entries = 0;
                    for (const Series& sr : p.series) entries += sr.label.empty() ? 0 : 1;
                    const double panel_px = h * height;
                    const double share = std::min(0.65, (17.0 * entries + 30.0) / panel_px);
                    body << "set key inside top right opaque box\nset offsets " << xo << ", graph "
                         << share / (1.0 - share) << ", 0\n";
                } else {
                    body << "unset key\nset offsets " << xo << ", 0, 0\n";
                }
            }
            // An empty panel still takes its place, so that the others keep theirs.
            // (With a y range: gnuplot refuses to autoscale a plot with no defined point.)
            body << (plot.empty() ? "plot [][0:1] NaN notitle" : plot) << "\n";
        }
        body << "unset multiplot\n";
    }
    dat.close();
    if (block == 0) return false;
    {
        std::ofstream gp(figdir / (f.name + ".gp"));
        const std::string size = std::to_string(width) + "," + std::to_string(height);
        gp << "# generated by bedwave report\nset encoding utf8\nset termoption noenhanced\n"
           << "set grid\nset key below\n"
           << "set terminal svg size " << size << " noenhanced\nset output '" << f.name << ".svg'\n"
           << body.str() << "set output\n";
        if (!png_terminal.empty())
            gp << "reset\nset encoding utf8\nset termoption noenhanced\nset grid\n"
               << "set key below\nset terminal " << png_terminal << " size " << size
               << " noenhanced\nset output '" << f.name << ".png'\n"
               << body.str() << "set output\n";
    }
    // POSIX shell single quoting of the directory (any character but ' is literal inside).
    std::string q;
    for (char c : figdir.string()) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    const std::string cmd = "cd '" + q + "' && gnuplot '" + f.name + ".gp' 2> '" + f.name + ".log'";
    return std::system(cmd.c_str()) == 0 && fs::exists(figdir / (f.name + ".svg")) &&
           (png_terminal.empty() || fs::exists(figdir / (f.name + ".png")));
}

void replace_all(std::string& s, const std::string& from, const std::string& to) {
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
}

// The SVG text of a figure for inlining: without the XML declaration and DOCTYPE (an inline
// <svg> element is HTML5 content), and with every element id prefixed per figure so that the
// ids gnuplot writes into every file (gpPt0, gnuplot_canvas, ...) are unique in the page.
// gnuplot also repeats ids inside one file (gnuplot_plot_1 in every panel of a multiplot, and
// for the key entry): a repeated id gets "-2", "-3", ... (references point at the <defs>,
// which come first, so they keep their target).
std::string svg_inline(const fs::path& p, const std::string& prefix) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string s = ss.str();
    const auto at = s.find("<svg");
    if (at == std::string::npos) return {};
    s = s.substr(at);
    std::map<std::string, int> seen;
    std::string out;
    out.reserve(s.size() + s.size() / 8);
    std::size_t i = 0;
    while (i < s.size()) {
        const std::size_t a = s.find(" id=", i);
        if (a == std::string::npos || a + 4 >= s.size() || (s[a + 4] != '"' && s[a + 4] != '\'')) {
            if (a == std::string::npos) {
                out.append(s, i, std::string::npos);
                break;
            }
            out.append(s, i, a + 4 - i);
            i = a + 4;
            continue;
        }
        const char q = s[a + 4];
        const std::size_t e = s.find(q, a + 5);
        if (e == std::string::npos) {
            out.append(s, i, std::string::npos);
            break;
        }
        const std::string id = s.substr(a + 5, e - a - 5);
        out.append(s, i, a + 5 - i);
        out += prefix;
        out += id;
        if (const int n = ++seen[id]; n > 1) {
            out += '-';
            out += std::to_string(n);
        }
        out += q;
        i = e + 1;
    }
    // gnuplot quotes attributes with ' and " alike.
    for (const char* q : {"\"", "'"})
        replace_all(out, std::string("href=") + q + "#", std::string("href=") + q + "#" + prefix);
    replace_all(out, "url(#", "url(#" + prefix);
    return out;
}

std::string md_cell(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '|')
            o += "\\|";
        else if (c == '\n')
            o += ' ';
        else
            o += c;
    }
    return o;
}

// Anchor of section k (HTML id, table of contents).
std::string anchor(std::size_t k) {
    return "sec-" + std::to_string(k + 1);
}

}  // namespace

FigureSink make_sink(const fs::path& d, bool png, ReportResult* result) {
    FigureSink s;
    s.figdir = d / "figures";
    s.gnuplot_found = gnuplot_on_path();
    s.result = result;
    if (result) result->gnuplot_found = s.gnuplot_found;
    if (s.gnuplot_found) {
        fs::create_directories(s.figdir);
        if (png) s.png_terminal = gnuplot_png_terminal();
    }
    return s;
}

bool FigureSink::add(Section& s, const Figure& f) {
    if (!has_data(f)) return false;
    if (!gnuplot_found) {
        s.text("(figure " + f.name + " not drawn: gnuplot was not found on PATH)");
        return false;
    }
    if (!draw(figdir, f, png_terminal)) {
        s.text("gnuplot failed on figure " + f.name + " (see figures/" + f.name + ".log).");
        return false;
    }
    s.figure(f.name, f.title, f.caption);
    if (result) result->figures.push_back(f.name);
    return true;
}

namespace {

void md_table(std::ostringstream& o, const Table& t) {
    o << "|";
    for (const auto& h : t.header) o << ' ' << md_cell(h) << " |";
    o << "\n|";
    for (std::size_t i = 0; i < t.header.size(); ++i) o << " --- |";
    o << "\n";
    for (const auto& r : t.rows) {
        o << "|";
        for (const auto& c : r) o << ' ' << md_cell(c) << " |";
        o << "\n";
    }
    o << "\n";
}

void html_table(std::ostringstream& o, const Table& t) {
    o << "<div class=\"table-wrap\"><table>\n<tr>";
    for (const auto& h : t.header) o << "<th>" << html_escape(h) << "</th>";
    o << "</tr>\n";
    for (const auto& r : t.rows) {
        o << "<tr>";
        for (const auto& c : r) o << "<td>" << html_escape(c) << "</td>";
        o << "</tr>\n";
    }
    o << "</table></div>\n";
}

std::string csv_href(const Table& t) {
    return "figures/" + t.name + ".csv";
}

std::string figure_label(int n, const Block& b) {
    std::string l = "Figure ";
    l += std::to_string(n);
    l += ". ";
    l += b.title.empty() ? b.text : b.title;
    l += '.';
    return l;
}

}  // namespace

std::string render_md(const std::string& title, const std::vector<Section>& secs) {
    std::ostringstream o;
    o << "# " << title << "\n\n";
    int fig = 0;
    for (const auto& s : secs) {
        o << "## " << s.heading << "\n\n";
        for (const auto& b : s.blocks) {
            if (b.kind == Block::Kind::text) {
                o << b.text << "\n\n";
            } else if (b.kind == Block::Kind::figure) {
                // The alt text is the file name: a title may hold brackets ([compute]).
                o << "![" << b.text << "](figures/" << b.text << ".svg)\n\n*"
                  << figure_label(++fig, b) << "*" << (b.caption.empty() ? "" : " " + b.caption)
                  << "\n\n";
            } else if (b.kind == Block::Kind::link) {
                o << "[" << b.text << "](" << b.target << ")\n\n";
            } else if (b.table.headline) {
                md_table(o, b.table);
                if (!b.table.name.empty()) o << "[CSV](" << csv_href(b.table) << ")\n\n";
            } else {
                // GitHub renders the HTML block collapsed; other viewers show the table.
                o << "<details><summary>" << html_escape(b.table.title) << "</summary>\n\n";
                md_table(o, b.table);
                if (!b.table.name.empty()) o << "[CSV](" << csv_href(b.table) << ")\n\n";
                o << "</details>\n\n";
            }
        }
    }
    return o.str();
}

std::string render_html(const std::string& title, const std::vector<Section>& secs,
                        const fs::path& figdir) {
    std::ostringstream o;
    o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>"
      << html_escape(title) << "</title>\n<style>\n"
      << "body{font-family:sans-serif;line-height:1.45;max-width:1100px;margin:auto;"
         "padding:1em;color:#111}\n"
      << "h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;margin-top:1.6em}\n"
      << ".table-wrap{overflow-x:auto;max-width:100%}\n"
      << "table{border-collapse:collapse;margin:0.6em 0}td,th{border:1px solid #bbb;"
         "padding:2px 6px;text-align:left;vertical-align:top}th{background:#f2f2f2}\n"
      << "figure{margin:1.2em 0}figure svg{display:block;width:100%;max-width:900px;"
         "height:auto}\n"
      << "figcaption{max-width:900px;font-size:0.95em}\n"
      << "details{margin:0.5em 0;border:1px solid #ddd;padding:0.3em 0.6em}"
         "summary{cursor:pointer;font-weight:bold}\n"
      << ".verdict td:first-child{font-weight:bold}\n"
      << "@media (max-width:640px){body{padding:0.5em;font-size:15px}"
         "table{font-size:0.85em}}\n"
      << "@media print{body{max-width:none;padding:0}nav{display:none}"
         "figure{break-inside:avoid;page-break-inside:avoid}"
         "h2{break-after:avoid;page-break-after:avoid}"
         "figure svg{max-width:17cm}}\n"
      << "</style>\n</head>\n<body>\n"
      << "<h1>" << html_escape(title) << "</h1>\n<nav><ul>\n";
    for (std::size_t k = 0; k < secs.size(); ++k)
        o << "<li><a href=\"#" << anchor(k) << "\">" << html_escape(secs[k].heading)
          << "</a></li>\n";
    o << "</ul></nav>\n";
    int fig = 0;
    for (std::size_t k = 0; k < secs.size(); ++k) {
        const Section& s = secs[k];
        o << "<h2 id=\"" << anchor(k) << "\">" << html_escape(s.heading) << "</h2>\n";
        for (const auto& b : s.blocks) {
            if (b.kind == Block::Kind::text) {
                o << "<p>" << html_escape(b.text) << "</p>\n";
            } else if (b.kind == Block::Kind::figure) {
                // Built by appends: GCC 12 warns falsely (-Wrestrict) on "f" + to_string(...).
                std::string prefix = "f";
                prefix += std::to_string(++fig);
                prefix += '-';
                o << "<figure id=\"fig-" << html_escape(b.text) << "\">\n"
                  << svg_inline(figdir / (b.text + ".svg"), prefix) << "\n<figcaption><b>"
                  << html_escape(figure_label(fig, b)) << "</b>"
                  << (b.caption.empty() ? "" : " " + html_escape(b.caption))
                  << "</figcaption>\n</figure>\n";
            } else if (b.kind == Block::Kind::link) {
                o << "<p><a href=\"" << html_escape(b.target) << "\">" << html_escape(b.text)
                  << "</a></p>\n";
            } else if (b.table.headline) {
                o << "<div class=\"verdict\"";
                if (!b.table.name.empty()) o << " id=\"tab-" << html_escape(b.table.name) << "\"";
                o << ">\n";
                html_table(o, b.table);
                o << "</div>\n";
                if (!b.table.name.empty())
                    o << "<p><a href=\"" << html_escape(csv_href(b.table)) << "\">"
                      << html_escape(b.table.name) << ".csv</a></p>\n";
            } else {
                o << "<details";
                if (!b.table.name.empty()) o << " id=\"tab-" << html_escape(b.table.name) << "\"";
                o << "><summary>" << html_escape(b.table.title) << " (" << b.table.rows.size()
                  << (b.table.rows.size() == 1 ? " row" : " rows") << ")</summary>\n";
                html_table(o, b.table);
                if (!b.table.name.empty())
                    o << "<p><a href=\"" << html_escape(csv_href(b.table)) << "\">"
                      << html_escape(b.table.name) << ".csv</a></p>\n";
                o << "</details>\n";
            }
        }
    }
    o << "</body>\n</html>\n";
    return o.str();
}

void collect_tables(std::vector<Section>& secs, const fs::path& figdir) {
    std::set<std::string> names;
    Section end{"Tables", {}};
    int k = 0;
    for (Section& s : secs) {
        for (Block& b : s.blocks) {
            if (b.kind != Block::Kind::table) continue;
            Table& t = b.table;
            ++k;
            if (t.name.empty()) {
                t.name = "table_";
                t.name += std::to_string(k);
            }
            for (char& c : t.name)
                if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') c = '_';
            const std::string base = t.name;
            for (int n = 2; names.count(t.name); ++n) {
                t.name = base;
                t.name += '_';
                t.name += std::to_string(n);
            }
            names.insert(t.name);
            if (t.title.empty()) t.title = s.heading + ": table";
            fs::create_directories(figdir);
            write_text(figdir / (t.name + ".csv"), csv_text(t));
            if (t.headline) continue;
            Block link{Block::Kind::link,
                       "Table: " + t.title + " (in Tables, at the end)",
                       {},
                       "#tab-" + t.name};
            end.blocks.push_back(std::move(b));
            b = std::move(link);
        }
    }
    if (end.blocks.empty()) return;
    end.blocks.insert(end.blocks.begin(),
                      Block{Block::Kind::text,
                            "Every table of the report, collapsed (click a title to open it); "
                            "each is also a CSV file in figures/, with the same cells.",
                            {},
                            {}});
    secs.push_back(std::move(end));
}

void write_text(const fs::path& p, const std::string& s) {
    std::ofstream f(p);
    f << s;
    if (!f) throw RunError("cannot write " + p.string());
}

void write_document(const fs::path& d, const std::string& title, std::vector<Section> secs,
                    const FigureSink& sink, const ReportOptions& options, ReportResult& res) {
    collect_tables(secs, sink.figdir);
    for (const auto& s : secs) res.sections.push_back(s.heading);
    if (options.markdown) write_text(d / "report.md", render_md(title, secs));
    if (options.html) {
        write_text(d / "report.html", render_html(title, secs, sink.figdir));
        res.reference_problems = check_report_references(d.string(), options.png);
    }
}

}  // namespace bedwave::report::detail
