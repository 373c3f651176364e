#include "pipeline/headline.hpp"

#include <cmath>

#include "core/format.hpp"
#include "core/json.hpp"
#include "report/headline.hpp"

namespace bedwave::pipeline {

namespace {

using json::number_at;

// "0.407 ± 0.003" from dem.estimates.<name>, or the plain dem.wave value without an estimate.
std::string estimate(const json::Value& dem, const std::string& name) {
    if (const json::Value* e = json::find_path(dem, "estimates." + name))
        return with_error(number_at(*e, "value"), number_at(*e, "sem"));
    const json::Value* w = json::find(dem, "wave");
    return rounded(w ? number_at(*w, name) : std::nan(""), 4);
}

}  // namespace

std::string headline(const std::filesystem::path& out) {
    const auto path = out / "summary.json";
    if (!std::filesystem::exists(path)) return "";
    const json::Value s = json::parse_file(path.string());
    std::string h;
    if (const json::Value* dem = json::find(s, "dem")) {
        // A wave pattern that did not travel: at rest, said on the first line and in a WARNING.
        const std::string standing = report::standing_pattern(*dem);
        const json::Value* wave = json::find(*dem, "wave");
        if (wave) {
            const json::Value* present = json::find(*wave, "present");
            const bool yes = present && present->is_boolean() && present->get<bool>();
            h += "  wave present   " + std::string(!standing.empty() ? "at rest"
                                                   : yes             ? "yes"
                                                                     : "no");
            const double k = number_at(*wave, "waves_in_box");
            if (std::isfinite(k)) {
                // Without a wave the mode is that of the noise: said as such, not as waves.
                const std::string n = shortest(k);
                h += " (" +
                     (yes ? n + (k == 1 ? " wave" : " waves") : "the noise's dominant mode: " + n) +
                     " in the box, wavelength " + rounded(number_at(*wave, "wavelength"), 4) + ")";
            }
            h += "\n";
            h += "  speed          " + estimate(*dem, "speed") + "\n";
            h += "  amplitude      " + estimate(*dem, "amplitude") + "\n";
            h += "  plateau phi    " + estimate(*dem, "phi_plateau") + "\n";
        }
        if (const json::Value* e = json::find(*dem, "errors")) {
            const double blocks = number_at(*e, "blocks");
            h += "  (± standard errors: block bootstrap over " + shortest(blocks) + " blocks of " +
                 rounded(number_at(*e, "block_time"), 3) + " time units";
            const json::Value* r = json::find(*dem, "realizations");
            if (r && r->is_number_integer() && r->get<int>() > 1)
                h += ", " + std::to_string(r->get<int>()) + " realizations";
            h += ")\n";
            const json::Value* lb = json::find(*e, "lower_bound");
            if (lb && lb->is_boolean() && lb->get<bool>()) {
                h += "  WARNING: the averaging window is short for its correlation time "
                     "(tau_int = " +
                     rounded(number_at(*e, "tau_int_time"), 3) +
                     " time units): the errors are lower bounds\n";
            }
        }
        if (!standing.empty()) {
            h += "  WARNING: no travelling wave: the bed is at rest, a frozen pattern (" +
                 standing +
                 "; dem.wave.travelling = false); its numbers describe a static packing\n";
        }
        if (const std::string bad = report::inconsistent_realizations(*dem); !bad.empty()) {
            h += "  WARNING: the realizations disagree beyond their standard errors on " + bad +
                 " (dem.realization_consistency): the errors understate the spread between "
                 "independent runs; dem.estimates.<name>.sem_scaled is the error that spread "
                 "supports (more realizations: rerun with --resume --set "
                 "dem.realizations=N)\n";
        }
        if (const json::Value* st = json::find_path(*dem, "stationarity.stationary")) {
            if (st->is_boolean() && !st->get<bool>()) {
                h += "  WARNING: not stationary: the second half of the averaging window differs "
                     "from the first by more than 3 standard errors (dem.stationarity); a longer "
                     "dem.t_spinup is needed for a window-independent mean\n";
            }
        }
    }
    if (const json::Value* tw = json::find_path(s, "tfm.wave")) {
        const json::Value* present = json::find(*tw, "present");
        const bool yes = present && present->is_boolean() && present->get<bool>();
        h += "  two-fluid wave " + std::string(yes ? "yes" : "no");
        if (yes) {
            const json::Value* wp = json::find_path(s, "tfm.work_precision");
            const double es = wp ? number_at(*wp, "speed_error") : std::nan("");
            const double ea = wp ? number_at(*wp, "amplitude_error") : std::nan("");
            h += ": speed " + with_error(number_at(*tw, "speed"), es) + ", amplitude " +
                 with_error(number_at(*tw, "amplitude"), ea) +
                 " (± grid error by Richardson; n/a: the grids are not in the asymptotic range)";
        }
        h += "\n";
    }
    const auto report = out / "report.html";
    if (std::filesystem::exists(report)) h += "  report         " + report.string() + "\n";
    return h;
}

}  // namespace bedwave::pipeline
