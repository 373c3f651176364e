#include "report/report_doc.hpp"
#include "report/gnuplot.hpp"
#include "core/format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <sstream>

#include "core/errors.hpp"

namespace bedwave::report {

std::string html_escape(const std::string& s) {
    std::string o;
    o.reserve(s.size());
    for (char c : s) {
        switch (c) {
            case '&': o += "&amp;"; break;
            case '<': o += "&lt;"; break;
            case '>': o += "&gt;"; break;
            case '"': o += "&quot;"; break;
            case '\'': o += "&#39;"; break;
            default: o += c;
        }
    }
    return o;
}

}  // namespace bedwave::report

namespace bedwave::report::detail {

std::string value_text(const json::Value& v) {
    if (v.is_number()) return v.is_number_integer() ? std::to_string(v.get<std::int64_t>()) : rounded(v.get<double>(), 4);
    if (v.is_string()) return v.get<std::string>();
    if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
    if (v.is_null()) return "n/a";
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

std::string with_error(double value, double sem) {
    if (!std::isfinite(value)) return rounded(value, 4);
    if (!(std::isfinite(sem) && sem > 0.0)) return rounded(value, 4);
    // Decimal position of the last kept digit of the sem.
    int last = static_cast<int>(std::floor(std::log10(sem)));
    if (sem / std::pow(10.0, last) < 2.0) --last;  // leading digit 1: keep two digits
    if (last >= 0) {
        const double unit = std::pow(10.0, last);
        return fmt::format("{:.0f} ± {:.0f}", std::round(value / unit) * unit,
                           std::round(sem / unit) * unit);
    }
    return fmt::format("{:.{}f} ± {:.{}f}", value, -last, sem, -last);
}

bool has_data(const Figure& f) {
    for (const auto& s : f.series)
        if (!s.x.empty() && s.x.size() == s.y.size()) return true;
    return false;
}

namespace {

// [lo, hi] of the finite y values of f, padded by 20 % of the span; false if none.
bool value_range(const Figure& f, double& lo, double& hi) {
    lo = INFINITY;
    hi = -INFINITY;
    for (const auto& s : f.series)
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

// Writes figures/<name>.dat (one gnuplot index block per series), <name>.gp, and runs gnuplot
// for <name>.svg and (png_terminal not empty) <name>.png. Returns false if gnuplot failed.
bool draw(const fs::path& figdir, const Figure& f, const std::string& png_terminal) {
    std::ofstream dat(figdir / (f.name + ".dat"));
    std::ostringstream plot;
    int block = 0;
    for (const auto& s : f.series) {
        if (s.x.empty() || s.x.size() != s.y.size()) continue;
        dat << "# " << s.label << "\n";
        const bool errs = s.err.size() == s.x.size();
        // A line must follow x (the /compare points need not be sorted in phi).
        std::vector<std::size_t> order(s.x.size());
        std::iota(order.begin(), order.end(), std::size_t{0});
        if (s.lines)
            std::stable_sort(order.begin(), order.end(),
                             [&](std::size_t a, std::size_t b) { return s.x[a] < s.x[b]; });
        std::size_t written = 0;
        for (std::size_t i : order) {
            // gnuplot would draw NaN as a gap; a skipped point says the same thing.
            if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
            if ((f.logscale_x && s.x[i] <= 0.0) || (f.logscale_y && s.y[i] <= 0.0)) continue;
            dat << s.x[i] << ' ' << s.y[i];
            if (errs) dat << ' ' << (std::isfinite(s.err[i]) ? s.err[i] : 0.0);
            dat << '\n';
            ++written;
        }
        // gnuplot refuses an empty index block: a series with no drawable point is left out
        // (its comment line starts no block, so the numbering stays right).
        if (written == 0) continue;
        dat << "\n\n";
        std::string label = s.label;
        for (char& c : label)
            if (c == '\'') c = '`';
        plot << (block == 0 ? "plot " : ", \\\n     ") << "'" << f.name << ".dat' index " << block
             // A sparse line (a few sweep points, a short branch) gets markers at its points.
             << (errs ? " using 1:2:3 with yerrorbars"
                      : (s.lines ? (written < 20 ? " using 1:2 with linespoints lw 2"
                                                 : " using 1:2 with lines lw 2")
                                 : " using 1:2 with points"))
             << (s.style.empty() ? "" : " " + s.style) << " title '" << label << "'";
        ++block;
    }
    dat.close();
    if (block == 0) return false;
    {
        std::ofstream gp(figdir / (f.name + ".gp"));
        gp << "# generated by bedwave report\nset encoding utf8\nset termoption noenhanced\n"
           << "set grid\nset key outside right top\n"
           << "set title '" << f.title << "' noenhanced\n"
           << "set xlabel '" << f.xlabel << "' noenhanced\nset ylabel '" << f.ylabel
           << "' noenhanced\n";
        if (f.logscale_x) gp << "set logscale x\n";
        if (f.logscale_y) gp << "set logscale y\n";
        double lo = 0.0, hi = 0.0;
        if (f.range_from_values && value_range(f, lo, hi))
            gp << "set yrange [" << lo << ":" << hi << "]\n";
        gp << "set terminal svg size 720,480 noenhanced\nset output '" << f.name << ".svg'\n"
           << plot.str() << "\nset output\n";
        if (!png_terminal.empty())
            gp << "set terminal " << png_terminal << " size 720,480 noenhanced\nset output '"
               << f.name << ".png'\nreplot\nset output\n";
    }
    // POSIX shell single quoting of the directory (any character but ' is literal inside).
    std::string q;
    for (char c : figdir.string()) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    const std::string cmd =
        "cd '" + q + "' && gnuplot '" + f.name + ".gp' 2> '" + f.name + ".log'";
    return std::system(cmd.c_str()) == 0 && fs::exists(figdir / (f.name + ".svg")) &&
           (png_terminal.empty() || fs::exists(figdir / (f.name + ".png")));
}

void replace_all(std::string& s, const std::string& from, const std::string& to) {
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
}

// The SVG text of a figure for inlining: without the XML declaration and DOCTYPE (an inline
// <svg> element is HTML5 content), and with every element id prefixed by the figure name so
// that the ids gnuplot reuses in every file (gpPt0, ...) are unique in the page.
std::string svg_inline(const fs::path& p, const std::string& prefix) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string s = ss.str();
    const auto at = s.find("<svg");
    if (at == std::string::npos) return {};
    s = s.substr(at);
    // gnuplot quotes attributes with ' and " alike.
    for (const char* q : {"\"", "'"}) {
        replace_all(s, std::string(" id=") + q, std::string(" id=") + q + prefix);
        replace_all(s, std::string("href=") + q + "#", std::string("href=") + q + "#" + prefix);
    }
    replace_all(s, "url(#", "url(#" + prefix);
    return s;
}

std::string md_cell(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '|') o += "\\|";
        else if (c == '\n') o += ' ';
        else o += c;
    }
    return o;
}

// Anchor of section k (HTML id, table of contents).
std::string anchor(std::size_t k) { return "sec-" + std::to_string(k + 1); }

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
    s.text(f.title + ":");
    s.figure(f.name);
    if (!f.caption.empty()) s.text(f.caption);
    if (result) result->figures.push_back(f.name);
    return true;
}

std::string render_md(const std::string& title, const std::vector<Section>& secs) {
    std::ostringstream o;
    o << "# " << title << "\n\n";
    for (const auto& s : secs) {
        o << "## " << s.heading << "\n\n";
        for (const auto& b : s.blocks) {
            if (b.kind == Block::Kind::text) {
                o << b.text << "\n\n";
            } else if (b.kind == Block::Kind::figure) {
                o << "![" << b.text << "](figures/" << b.text << ".svg)\n\n";
            } else if (b.kind == Block::Kind::link) {
                o << "[" << b.text << "](" << b.target << ")\n\n";
            } else {
                o << "|";
                for (const auto& h : b.table.header) o << ' ' << md_cell(h) << " |";
                o << "\n|";
                for (std::size_t i = 0; i < b.table.header.size(); ++i) o << " --- |";
                o << "\n";
                for (const auto& r : b.table.rows) {
                    o << "|";
                    for (const auto& c : r) o << ' ' << md_cell(c) << " |";
                    o << "\n";
                }
                o << "\n";
            }
        }
    }
    return o.str();
}

std::string render_html(const std::string& title, const std::vector<Section>& secs,
                        const fs::path& figdir) {
    std::ostringstream o;
    o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
      << html_escape(title) << "</title>\n<style>\n"
      << "body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}\n"
      << "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;"
         "padding:2px 6px;text-align:left}\nfigure{margin:1em 0}\n</style>\n</head>\n<body>\n"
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
                  << svg_inline(figdir / (b.text + ".svg"), prefix) << "\n<figcaption>"
                  << html_escape(b.text) << "</figcaption>\n</figure>\n";
            } else if (b.kind == Block::Kind::link) {
                o << "<p><a href=\"" << html_escape(b.target) << "\">" << html_escape(b.text)
                  << "</a></p>\n";
            } else {
                o << "<table>\n<tr>";
                for (const auto& h : b.table.header) o << "<th>" << html_escape(h) << "</th>";
                o << "</tr>\n";
                for (const auto& r : b.table.rows) {
                    o << "<tr>";
                    for (const auto& c : r) o << "<td>" << html_escape(c) << "</td>";
                    o << "</tr>\n";
                }
                o << "</table>\n";
            }
        }
    }
    o << "</body>\n</html>\n";
    return o.str();
}

void write_text(const fs::path& p, const std::string& s) {
    std::ofstream f(p);
    f << s;
    if (!f) throw RunError("cannot write " + p.string());
}

void write_document(const fs::path& d, const std::string& title, const std::vector<Section>& secs,
                    const FigureSink& sink, const ReportOptions& options, ReportResult& res) {
    for (const auto& s : secs) res.sections.push_back(s.heading);
    if (options.markdown) write_text(d / "report.md", render_md(title, secs));
    if (options.html) {
        write_text(d / "report.html", render_html(title, secs, sink.figdir));
        res.reference_problems = check_report_references(d.string(), options.png);
    }
}

}  // namespace bedwave::report::detail
