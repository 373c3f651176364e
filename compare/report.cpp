#include "compare/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <optional>
#include <sstream>

#include "core/errors.hpp"
#include "core/h5.hpp"
#include "core/json.hpp"

namespace bedwave::compare {

namespace fs = std::filesystem;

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

namespace {

// ------------------------------------------------------------------ document model

struct Table {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
};

struct Block {
    enum class Kind { text, table, figure } kind = Kind::text;
    std::string text;  // paragraph, or figure name
    Table table;
};

struct Section {
    std::string heading;
    std::vector<Block> blocks;
    void text(std::string t) { blocks.push_back({Block::Kind::text, std::move(t), {}}); }
    void add(Table t) { blocks.push_back({Block::Kind::table, {}, std::move(t)}); }
    void figure(std::string name) { blocks.push_back({Block::Kind::figure, std::move(name), {}}); }
};

std::string num(double x) {
    if (!std::isfinite(x)) return "n/a";
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", x);
    return b;
}

std::string value_text(const json::Value& v) {
    if (v.is_number()) return v.is_integer() ? std::to_string(v.as_int()) : num(v.as_number());
    if (v.is_string()) return v.as_string();
    if (v.is_bool()) return v.as_bool() ? "true" : "false";
    if (v.is_null()) return "n/a";
    return json::dump(v, 0);
}

// Flattens nested objects into dotted keys (dem.wave.branches.compaction_points ...).
void flatten(const json::Value& v, const std::string& prefix, Table& t) {
    for (const auto& [k, m] : v.as_object()) {
        const std::string key = prefix.empty() ? k : prefix + "." + k;
        if (m.is_object()) {
            flatten(m, key, t);
        } else {
            t.rows.push_back({key, value_text(m)});
        }
    }
}

double number_at(const json::Value& v, std::string_view key) {
    const json::Value* m = v.find(key);
    return m && (m->is_number() || m->is_null()) ? m->as_number_or_nan() : std::nan("");
}

// ------------------------------------------------------------------ figures

struct Series {
    Series(std::string label_, std::vector<double> x_, std::vector<double> y_,
           std::vector<double> err_ = {}, bool lines_ = false)
        : label(std::move(label_)), x(std::move(x_)), y(std::move(y_)), err(std::move(err_)),
          lines(lines_) {}
    std::string label;
    std::vector<double> x, y, err;  // err empty: no error bars
    bool lines = false;
};

struct Figure {
    std::string name, title, xlabel, ylabel;
    std::vector<Series> series;
    // y range from the values alone (padded), not the error bars: the viscosity estimates
    // divide by du_z/dz, and their error bars blow up where it vanishes (the plateau).
    bool range_from_values = false;
};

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

// Data read from results.h5, empty when the path does not exist.
struct H5Reader {
    const H5In* in = nullptr;
    std::vector<double> get(const std::string& p) const {
        return in && in->is_dataset(p) ? in->read(p) : std::vector<double>{};
    }
};

// A figure is drawn only if some series has data (the figure list says what was shown).
bool has_data(const Figure& f) {
    for (const auto& s : f.series)
        if (!s.x.empty() && s.x.size() == s.y.size()) return true;
    return false;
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
        for (std::size_t i : order) {
            // gnuplot would draw NaN as a gap; a skipped point says the same thing.
            if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
            dat << s.x[i] << ' ' << s.y[i];
            if (errs) dat << ' ' << (std::isfinite(s.err[i]) ? s.err[i] : 0.0);
            dat << '\n';
        }
        dat << "\n\n";
        std::string label = s.label;
        for (char& c : label)
            if (c == '\'') c = '`';
        plot << (block == 0 ? "plot " : ", \\\n     ") << "'" << f.name << ".dat' index " << block
             << (errs ? " using 1:2:3 with yerrorbars"
                      : (s.lines ? " using 1:2 with lines lw 2" : " using 1:2 with points"))
             << " title '" << label << "'";
        ++block;
    }
    dat.close();
    {
        std::ofstream gp(figdir / (f.name + ".gp"));
        gp << "# generated by bedwave report\nset encoding utf8\nset termoption noenhanced\n"
           << "set grid\nset key outside right top\n"
           << "set title '" << f.title << "' noenhanced\n"
           << "set xlabel '" << f.xlabel << "' noenhanced\nset ylabel '" << f.ylabel
           << "' noenhanced\n";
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

std::string svg_inline(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string s = ss.str();
    // Strip the XML declaration and DOCTYPE: an inline <svg> element is HTML5 content.
    const auto at = s.find("<svg");
    return at == std::string::npos ? std::string() : s.substr(at);
}

// Splits a profile field into the compaction (branch -1) and dilation (+1) points.
void by_branch(const std::vector<double>& x, const std::vector<double>& y,
               const std::vector<double>& branch, Figure& f) {
    if (x.size() != y.size() || x.size() != branch.size()) return;
    Series c{"compaction", {}, {}, {}, false}, d{"dilation", {}, {}, {}, false};
    for (std::size_t i = 0; i < x.size(); ++i) {
        if (branch[i] < -0.5) {
            c.x.push_back(x[i]);
            c.y.push_back(y[i]);
        } else if (branch[i] > 0.5) {
            d.x.push_back(x[i]);
            d.y.push_back(y[i]);
        }
    }
    f.series.push_back(std::move(c));
    f.series.push_back(std::move(d));
}

std::vector<Figure> build_figures(const H5Reader& h5, const json::Value& summary) {
    std::vector<Figure> figs;
    const std::string P = "/dem/profiles/";
    const auto z = h5.get(P + "z");
    auto profile = [&](const std::string& field, const std::string& label) {
        Figure f{"profile_" + field, label + " vs z (co-travelling frame)", "z / d_p", label, {}};
        f.series.push_back({label, z, h5.get(P + field), h5.get(P + field + "_std"), false});
        figs.push_back(std::move(f));
    };
    profile("phi", "phi");
    profile("u_z", "u_z");
    profile("T", "T");
    profile("pressure", "Tr(sigma)/3");
    {
        Figure f{"normal_stresses", "normal stresses sigma_zz and sigma_xx vs z", "z / d_p",
                 "stress", {}};
        f.series.push_back({"sigma_zz", z, h5.get(P + "sigma_zz"), h5.get(P + "sigma_zz_std")});
        f.series.push_back({"sigma_xx", z, h5.get(P + "sigma_xx"), h5.get(P + "sigma_xx_std")});
        figs.push_back(std::move(f));
    }
    {
        Figure f{"temperature_tensor", "granular temperature tensor components vs z", "z / d_p",
                 "T_ii", {}};
        for (const char* c : {"T_xx", "T_yy", "T_zz"})
            f.series.push_back({c, z, h5.get(P + c), h5.get(P + c + "_std")});
        figs.push_back(std::move(f));
    }
    const auto phi = h5.get(P + "phi"), T = h5.get(P + "T"), p = h5.get(P + "pressure");
    const auto branch = h5.get(P + "branch");
    {
        Figure f{"T_vs_phi", "T vs phi by branch", "phi", "T", {}};
        by_branch(phi, T, branch, f);
        figs.push_back(std::move(f));
    }
    {
        Figure f{"pressure_vs_phi", "Tr(sigma)/3 vs phi by branch", "phi", "Tr(sigma)/3", {}};
        by_branch(phi, p, branch, f);
        figs.push_back(std::move(f));
    }
    {
        Figure f{"reduced_pressure_vs_phi", "Tr(sigma)/(3 phi T) vs phi by branch", "phi",
                 "Tr(sigma)/(3 phi T)", {}};
        std::vector<double> r;
        if (phi.size() == T.size() && phi.size() == p.size())
            for (std::size_t i = 0; i < phi.size(); ++i) r.push_back(p[i] / (phi[i] * T[i]));
        by_branch(phi, r, branch, f);
        figs.push_back(std::move(f));
    }
    {
        Figure f{"dudz_over_sqrtT", "(du_z/dz)/sqrt(T) vs z", "z / d_p", "(du_z/dz)/sqrt(T)", {}};
        f.series.push_back({"(du_z/dz)/sqrt(T)", z, h5.get(P + "dudz_over_sqrtT"),
                            h5.get(P + "dudz_over_sqrtT_std")});
        figs.push_back(std::move(f));
    }
    // From /compare: per branch, the measured values against each g0 model.
    const json::Value* cmp = summary.find("compare");
    std::vector<std::string> models;
    if (cmp && cmp->find("branches")) {
        const auto& br = cmp->at("branches");
        if (br.find("compaction") && br.at("compaction").find("g0_models"))
            for (const auto& [m, v] : br.at("compaction").at("g0_models").as_object())
                models.push_back(m);
    }
    {
        Figure f{"rdf_factor_vs_phi", "1 + 2(1+e) phi g_contact vs phi, DEM and g0 models",
                 "phi", "1 + 2(1+e) phi g0", {}};
        for (const char* b : {"compaction", "dilation"}) {
            const std::string g = std::string("/compare/") + b;
            const auto bphi = h5.get(g + "/phi");
            bool first = true;
            for (const auto& m : models) {
                const std::string k = g + "/ktgm/" + m;
                if (first) {
                    f.series.push_back({std::string("DEM ") + b, bphi,
                                        h5.get(k + "/eos_factor_measured"),
                                        h5.get(k + "/eos_factor_measured_std")});
                    first = false;
                }
                if (std::string(b) == "compaction")
                    f.series.push_back({m, bphi, h5.get(k + "/eos_factor"), {}, true});
            }
        }
        figs.push_back(std::move(f));
    }
    {
        Figure f{"mu_s_over_sqrtT", "mu_s/sqrt(T) vs phi: DEM estimate and KTGM (g0 models)",
                 "phi", "mu_s/sqrt(T)", {}};
        for (const char* b : {"compaction", "dilation"}) {
            const std::string g = std::string("/compare/") + b;
            f.series.push_back({std::string("DEM ") + b, h5.get(g + "/phi"),
                                h5.get(g + "/mu_s_over_sqrtT"), h5.get(g + "/mu_s_over_sqrtT_std")});
        }
        // KTGM mu_s is proportional to sqrt(T) at fixed phi: divided by the DEM's sqrt(T) it is
        // a function of phi alone, comparable across branches. Drawn from the dilation points.
        const std::string g = "/compare/dilation";
        const auto bphi = h5.get(g + "/phi"), bT = h5.get(g + "/T");
        for (const auto& m : models) {
            auto mu = h5.get(g + "/ktgm/" + m + "/mu_s");
            if (mu.size() != bT.size()) continue;
            for (std::size_t i = 0; i < mu.size(); ++i) mu[i] /= std::sqrt(bT[i]);
            f.series.push_back({"KTGM " + m, bphi, mu, {}, true});
        }
        f.range_from_values = true;
        figs.push_back(std::move(f));
    }
    {
        Figure f{"mu_b_over_sqrtT", "mu_b/sqrt(T) vs phi, estimates [compute] and [compute2] of the paper", "phi",
                 "mu_b/sqrt(T)", {}};
        for (const char* b : {"compaction", "dilation"}) {
            const std::string g = std::string("/compare/") + b;
            const auto bphi = h5.get(g + "/phi");
            f.series.push_back({std::string("[compute] ") + b, bphi, h5.get(g + "/mu_b_over_sqrtT"),
                                h5.get(g + "/mu_b_over_sqrtT_std")});
            f.series.push_back({std::string("[compute2] ") + b, bphi, h5.get(g + "/mu_b2_over_sqrtT"),
                                h5.get(g + "/mu_b2_over_sqrtT_std")});
        }
        f.range_from_values = true;
        figs.push_back(std::move(f));
    }
    std::vector<Figure> kept;
    for (auto& f : figs)
        if (has_data(f)) kept.push_back(std::move(f));
    return kept;
}

// ------------------------------------------------------------------ tables

Table stats_table(const json::Value& branches) {
    Table t{{"branch", "g0 model", "quantity", "median |rel err|", "mean |rel err|",
             "mean rel err", "count"},
            {}};
    for (const auto& [b, bv] : branches.as_object()) {
        const json::Value* models = bv.find("g0_models");
        if (!models) continue;
        for (const auto& [m, mv] : models->as_object()) {
            for (const char* q : {"pressure", "mu_s", "mu_b_compute", "mu_b_compute2"}) {
                const json::Value* s = mv.find(q);
                if (!s) continue;
                t.rows.push_back({b, m, q, num(number_at(*s, "median_abs_rel_error")),
                                  num(number_at(*s, "mean_abs_rel_error")),
                                  num(number_at(*s, "mean_rel_error")),
                                  value_text(s->at("count"))});
            }
        }
    }
    return t;
}

void fit_row(Table& t, const std::string& scope, const std::string& model,
             const std::string& quantity, const json::Value& f) {
    std::string params;
    const json::Value* e = f.find("errors");
    for (const auto& [k, v] : f.at("params").as_object()) {
        if (!params.empty()) params += "; ";
        params += k + " = " + num(v.as_number_or_nan());
        if (e && e->find(k)) params += " ± " + num(e->at(k).as_number_or_nan());
    }
    if (f.find("phi_max"))
        params += "; phi_max = " + num(number_at(f, "phi_max")) + " ± " +
                  num(number_at(f, "phi_max_std"));
    t.rows.push_back({scope, model, quantity, params, num(number_at(f, "chi2_dof")),
                      num(number_at(f, "r2")), value_text(f.at("n")),
                      f.find("status") ? value_text(f.at("status")) : ""});
}

Table fits_table(const json::Value& cmp) {
    Table t{{"scope", "g0 model", "quantity", "parameters (± 1 sigma)", "chi2/dof", "r2", "n",
             "status"},
            {}};
    if (const json::Value* br = cmp.find("branches")) {
        for (const auto& [b, bv] : br->as_object()) {
            const json::Value* models = bv.find("g0_models");
            if (!models) continue;
            for (const auto& [m, mv] : models->as_object()) {
                const json::Value* fits = mv.find("rate_correction_fits");
                if (!fits) continue;
                for (const auto& [q, f] : fits->as_object())
                    fit_row(t, b + " (rate correction)", m, q, f);
            }
        }
    }
    if (const json::Value* pm = cmp.find("phi_max_fits")) {
        for (const auto& [scope, sv] : pm->as_object())
            for (const auto& [m, f] : sv.as_object())
                fit_row(t, "phi_max fit (" + scope + ")", m, "pressure EOS", f);
    }
    return t;
}

// ------------------------------------------------------------------ renderers

std::string md_cell(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '|') o += "\\|";
        else if (c == '\n') o += ' ';
        else o += c;
    }
    return o;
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
      << "<h1>" << html_escape(title) << "</h1>\n";
    for (const auto& s : secs) {
        o << "<h2>" << html_escape(s.heading) << "</h2>\n";
        for (const auto& b : s.blocks) {
            if (b.kind == Block::Kind::text) {
                o << "<p>" << html_escape(b.text) << "</p>\n";
            } else if (b.kind == Block::Kind::figure) {
                o << "<figure>\n" << svg_inline(figdir / (b.text + ".svg"))
                  << "\n<figcaption>" << html_escape(b.text) << "</figcaption>\n</figure>\n";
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

bool gnuplot_on_path() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

// pngcairo if this gnuplot has it (Debian's gnuplot-nox does), else the libgd png terminal.
std::string png_terminal() {
    return std::system("gnuplot -e 'set terminal' 2>&1 | grep -q pngcairo") == 0 ? "pngcairo"
                                                                                 : "png";
}

}  // namespace

ReportResult write_report(const std::string& dir, const ReportOptions& options) {
    const fs::path d(dir);
    if (!fs::exists(d / "summary.json")) {
        throw InputError("report dir", '"' + dir + '"',
                         "a finished run directory containing summary.json");
    }
    const json::Value summary = json::parse_file((d / "summary.json").string());
    std::optional<H5In> in;
    if (fs::exists(d / "results.h5")) in.emplace((d / "results.h5").string());
    H5Reader h5{in ? &*in : nullptr};

    ReportResult res;
    std::vector<Section> secs;
    const std::string scene =
        summary.find("scene") ? value_text(summary.at("scene")) : std::string("(unnamed)");
    {
        Section s{"Run", {}};
        Table t{{"key", "value"}, {}};
        t.rows.push_back({"scene", scene});
        if (summary.find("version")) t.rows.push_back({"version", value_text(summary.at("version"))});
        if (summary.find("stages")) t.rows.push_back({"stages", value_text(summary.at("stages"))});
        if (summary.find("failed_stage"))
            t.rows.push_back({"failed_stage", value_text(summary.at("failed_stage"))});
        s.add(std::move(t));
        if (const json::Value* w = summary.find("stage_wall_s"); w && w->is_object()) {
            Table tw{{"stage", "wall time / s"}, {}};
            for (const auto& [k, v] : w->as_object()) tw.rows.push_back({k, value_text(v)});
            s.text("Stage wall times:");
            s.add(std::move(tw));
        }
        secs.push_back(std::move(s));
    }
    const json::Value* dem = summary.find("dem");
    if (dem && dem->find("wave") && dem->at("wave").is_object()) {
        Section s{"DEM wave", {}};
        Table t{{"dem.wave key", "value"}, {}};
        flatten(dem->at("wave"), "dem.wave", t);
        s.add(std::move(t));
        secs.push_back(std::move(s));
    }
    const json::Value* cmp = summary.find("compare");
    if (cmp && cmp->is_object()) {
        Section s{"Comparison with KTGM", {}};
        if (cmp->find("restitution"))
            s.text("Restitution e = " + value_text(cmp->at("restitution")) +
                   "; relative errors are (KTGM - DEM)/DEM at the DEM points of each branch.");
        if (const json::Value* br = cmp->find("branches")) {
            s.text("Discrepancy metrics per branch and g0 model:");
            s.add(stats_table(*br));
        }
        Table ft = fits_table(*cmp);
        if (!ft.rows.empty()) {
            s.text("Fits:");
            s.add(std::move(ft));
        }
        secs.push_back(std::move(s));
    }

    // Figures.
    std::vector<Figure> figs = build_figures(h5, summary);
    Section fsec{"Figures", {}};
    res.gnuplot_found = gnuplot_on_path();
    const fs::path figdir = d / "figures";
    if (figs.empty()) {
        fsec.text("No profile or comparison data in results.h5: no figures.");
    } else if (!res.gnuplot_found) {
        fsec.text("gnuplot was not found on PATH: this report has no figures (install gnuplot "
                  "and run `bedwave report DIR` again).");
    } else {
        fs::create_directories(figdir);
        const std::string term = options.png ? png_terminal() : std::string();
        for (const auto& f : figs) {
            if (draw(figdir, f, term)) {
                fsec.text(f.title + ":");
                fsec.figure(f.name);
                res.figures.push_back(f.name);
            } else {
                fsec.text("gnuplot failed on figure " + f.name + " (see figures/" + f.name +
                          ".log).");
            }
        }
    }
    secs.push_back(std::move(fsec));
    for (const auto& s : secs) res.sections.push_back(s.heading);

    const std::string title = "bedwave report: " + scene;
    if (options.markdown) write_text(d / "report.md", render_md(title, secs));
    if (options.html) write_text(d / "report.html", render_html(title, secs, figdir));
    return res;
}

}  // namespace bedwave::compare
