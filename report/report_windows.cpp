// The wave numbers per time window (summary dem.windows; pipeline/stage_dem.cpp write_windows):
// the figure, the table and the drift sentences of the run report and the sweep report.
#include <cmath>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "core/format.hpp"
#include "core/wave_shape.hpp"
#include "report/report_doc.hpp"

namespace bedwave::report::detail {

namespace {

std::vector<double> array_at(const json::Value& v, const std::string& path) {
    return numbers(json::find_path(v, path));
}

std::vector<double> mid_times(const json::Value& w) {
    const std::vector<double> b = array_at(w, "t_begin"), e = array_at(w, "t_end");
    std::vector<double> m;
    for (std::size_t k = 0; k < b.size() && k < e.size(); ++k) m.push_back(0.5 * (b[k] + e[k]));
    return m;
}

struct Quantity {
    const char* key;
    const char* label;
};
constexpr Quantity kWindowQuantities[] = {{"speed", "speed"},
                                          {"amplitude", "amplitude"},
                                          {"phi_plateau", "plateau phi"},
                                          {"plug_fraction", "plug fraction"}};

}  // namespace

Figure windows_figure(const std::vector<std::pair<std::string, const json::Value*>>& runs,
                      const std::string& name) {
    Figure f{name, "the wave per time window", "t (middle of the window)", "", {}};
    std::vector<Panel> panels;
    for (const Quantity& q : kWindowQuantities) panels.push_back({q.label, {}});
    int colour = 0, drawn = 0;
    for (const auto& [legend, w] : runs) {
        if (!w) continue;
        const std::vector<double> t = mid_times(*w);
        if (t.empty()) continue;
        ++drawn;
        const std::string style = "lc " + std::to_string(++colour) + " pt 7";
        for (std::size_t k = 0; k < std::size(kWindowQuantities); ++k) {
            const std::string key = kWindowQuantities[k].key;
            std::vector<double> v = array_at(*w, key + ".value"), e = array_at(*w, key + ".sem");
            if (v.size() != t.size()) continue;  // a number this run has no windows of
            if (e.size() != t.size()) e.clear();
            // The legend on the top panel only (the key is drawn there); one run: no key.
            panels[k].series.push_back(
                {k == 0 ? legend : std::string(), t, std::move(v), std::move(e), true});
            panels[k].series.back().style = style;
        }
    }
    if (drawn == 0) return f;
    for (Panel& p : panels)
        if (!p.series.empty()) f.panels.push_back(std::move(p));
    f.key_panel = drawn > 1 ? 0 : -1;
    f.pad_x = true;  // the first and last windows' error bars away from the axes
    f.caption =
        "The averaging window cut into dem.time_windows consecutive parts of equal length "
        "(summary dem.windows): each part's wave speed, amplitude, plateau phi and plug "
        "fraction (the share of the wavelength with phi > " +
        shortest(kPlugFractionPhi) +
        ") at the middle of its time span, "
        "with its standard error (block bootstrap with the full window's correlation time; all "
        "realizations' k-th parts together)" +
        std::string(drawn > 1 ? ", one colour per point" : "") +
        ". A stationary wave gives level rows within their error bars; a trend says the wave "
        "still develops, and towards what.";
    return f;
}

Table windows_table(const json::Value& w) {
    Table t{{"window", "t", "speed", "amplitude", "plateau phi", "phi_min", "plug fraction"}, {}};
    const std::vector<double> b = array_at(w, "t_begin"), e = array_at(w, "t_end");
    for (std::size_t k = 0; k < b.size() && k < e.size(); ++k) {
        std::vector<std::string> row{std::to_string(k + 1),
                                     rounded(b[k], 4) + " - " + rounded(e[k], 4)};
        for (const char* key : {"speed", "amplitude", "phi_plateau", "phi_min", "plug_fraction"}) {
            const std::vector<double> v = array_at(w, std::string(key) + ".value"),
                                      s = array_at(w, std::string(key) + ".sem");
            row.push_back(k < v.size() ? with_error(v[k], k < s.size() ? s[k] : std::nan("")) : "");
        }
        t.rows.push_back(std::move(row));
    }
    return t;
}

std::string windows_drift_text(const json::Value& w) {
    std::string out;
    int drifting = 0, compared = 0;
    for (const char* key : {"speed", "amplitude", "phi_plateau", "plug_fraction"}) {
        const std::vector<double> v = array_at(w, std::string(key) + ".value"),
                                  s = array_at(w, std::string(key) + ".sem");
        if (v.size() < 2 || s.size() != v.size()) continue;
        const double a = v.front(), b = v.back(), sa = s.front(), sb = s.back();
        const double z = (b - a) / std::hypot(sa, sb);
        if (!std::isfinite(z)) continue;
        ++compared;
        const bool moved = std::fabs(z) > 3.0;
        drifting += moved ? 1 : 0;
        out += (out.empty() ? "" : "; ") + std::string(key) + " " + with_error(a, sa) + " -> " +
               with_error(b, sb) + " (z = " + rounded(z, 2) + (moved ? ", changes" : "") + ")";
    }
    if (compared == 0) return "";
    return "First window against the last: " + out + ". " +
           (drifting == 0
                ? std::string("None differs by more than 3 standard errors: at this "
                              "resolution the wave is developed over the window.")
                : std::to_string(drifting) + " of them " + (drifting == 1 ? "differs" : "differ") +
                      " by more than 3 standard errors: the wave still changes over "
                      "the window.");
}

}  // namespace bedwave::report::detail
