// Scene parsing, validation and derived values (SPEC section 6). One reader per section; each
// key is read once, range-checked, and marked as consumed; whatever is left over in a section
// is an unknown key. All messages name the key, the value and the allowed range.
#include "core/scene.hpp"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <unistd.h>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "closures/drag.hpp"
#include "closures/g0.hpp"
#include "core/contact_formulas.hpp"
#include "core/errors.hpp"
#include "core/format.hpp"
#include "core/version.hpp"

namespace bedwave {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

const std::vector<std::string> kStages = {"dem", "tfm", "stability", "continuation", "compare",
                                          "report"};
const std::vector<std::string> kSections = {"scene",     "particles",    "gas",     "box",
                                            "dem",       "coarse",       "tfm",     "stability",
                                            "continuation", "compare",   "report",  "sweep",
                                            "derived"};
const std::vector<std::string> kObservables = {"phi", "velocity", "temperature_tensor", "stress",
                                               "rdf"};
// The time integrators of the two-fluid model (continuum/integrator.hpp make_integrator) and the
// schemes of each; tfm_integrator_labels() is derived from this table.
const std::vector<std::pair<std::string, std::vector<std::string>>> kIntegrators = {
    {"ida", {}}, {"petsc", {"bdf", "arkimex"}}};
const std::vector<std::string> kPetscSchemes = kIntegrators[1].second;

std::vector<std::string> integrator_names() {
    std::vector<std::string> v;
    for (const auto& [name, schemes] : kIntegrators) v.push_back(name);
    return v;
}

std::string join(const std::vector<std::string>& v, const std::string& sep = ", ") {
    std::string s;
    for (const auto& x : v) {
        if (!s.empty()) s += sep;
        s += x;
    }
    return s;
}


// Text of a node for messages: the TOML form of the value, with its type for non-scalars.
std::string show(const toml::node& n) {
    std::ostringstream o;
    if (auto s = n.as_string()) {
        o << '"' << s->get() << '"';
    } else if (auto f = n.as_floating_point()) {
        o << shortest(f->get());
    } else if (auto a = n.as_array()) {
        o << '[';
        for (std::size_t i = 0; i < a->size(); ++i) o << (i ? ", " : "") << show(*a->get(i));
        o << ']';
    } else if (n.is_table()) {
        o << "a table";
    } else {
        n.visit([&](auto&& x) { o << x; });
    }
    return o.str();
}

std::string type_name(const toml::node& n) {
    switch (n.type()) {
        case toml::node_type::string: return "a string";
        case toml::node_type::integer: return "an integer";
        case toml::node_type::floating_point: return "a float";
        case toml::node_type::boolean: return "a boolean";
        case toml::node_type::array: return "an array";
        case toml::node_type::table: return "a table";
        default: return "a date/time";
    }
}

// A TOML number as a double. Integers too large for an exact double are converted (rounded)
// rather than refused by toml++'s value<double>(), so the range check names them.
double as_double(const toml::node& n) {
    if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
    return n.value<double>().value();
}

// Reads the keys of one section, remembering which were used.
class SectionReader {
public:
    SectionReader(const toml::table* tbl, std::string section)
        : tbl_(tbl), section_(std::move(section)) {}

    // Number in a range. lo/hi inclusive unless the *_open flags say otherwise.
    void number(const std::string& key, double& out, double lo, double hi, bool lo_open = false,
                bool hi_open = false) {
        const toml::node* n = take(key);
        if (!n) return;
        if (!n->is_number()) wrong_type(key, *n, "a number");
        const double v = as_double(*n);
        check_range(key, v, lo, hi, lo_open, hi_open);
        out = v;
    }
    void integer(const std::string& key, long long& out, long long lo, long long hi) {
        const toml::node* n = take(key);
        if (!n) return;
        if (!n->is_integer()) wrong_type(key, *n, "an integer");
        const long long v = n->value<long long>().value();
        if (v < lo || v > hi) {
            throw InputError(full(key), std::to_string(v),
                             "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                 "]");
        }
        out = v;
    }
    void integer(const std::string& key, int& out, int lo, int hi) {
        long long v = out;
        integer(key, v, lo, hi);
        out = static_cast<int>(v);
    }
    void boolean(const std::string& key, bool& out) {
        const toml::node* n = take(key);
        if (!n) return;
        if (!n->is_boolean()) wrong_type(key, *n, "true or false");
        out = n->value<bool>().value();
    }
    // A string, one of `allowed` unless that is empty.
    void string(const std::string& key, std::string& out,
                const std::vector<std::string>& allowed = {}) {
        const toml::node* n = take(key);
        if (!n) return;
        if (!n->is_string()) wrong_type(key, *n, allowed.empty() ? "a string" : one_of(allowed));
        const std::string v = n->value<std::string>().value();
        if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
            throw InputError(full(key), '"' + v + '"', one_of(allowed));
        }
        out = v;
    }
    // A list of strings, each one of `allowed`, no repeats.
    void string_list(const std::string& key, std::vector<std::string>& out,
                     const std::vector<std::string>& allowed, bool allow_empty) {
        const toml::node* n = take(key);
        if (!n) return;
        const std::string want = "a list of " + one_of(allowed);
        const toml::array* a = n->as_array();
        if (!a) wrong_type(key, *n, want);
        std::vector<std::string> v;
        for (const auto& e : *a) {
            if (!e.is_string()) throw InputError(full(key), show(*n), want);
            const std::string s = e.value<std::string>().value();
            if (std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
                throw InputError(full(key), '"' + s + '"', want);
            }
            if (std::find(v.begin(), v.end(), s) != v.end()) {
                throw InputError(full(key), show(*n), want + " without repeats");
            }
            v.push_back(s);
        }
        if (v.empty() && !allow_empty) throw InputError(full(key), "[]", "a non-empty " + want);
        out = v;
    }
    void number3(const std::string& key, std::array<double, 3>& out, double lo) {
        const toml::node* n = take(key);
        if (!n) return;
        const std::string want = "an array of 3 numbers, each >= " + shortest(lo);
        const toml::array* a = n->as_array();
        if (!a || a->size() != 3) throw InputError(full(key), show(*n), want);
        for (std::size_t i = 0; i < 3; ++i) {
            const toml::node* e = a->get(i);
            if (!e || !e->is_number()) throw InputError(full(key), show(*n), want);
            const double v = as_double(*e);
            if (!(v >= lo) || !std::isfinite(v)) throw InputError(full(key), show(*n), want);
            out[i] = v;
        }
    }
    // A number, or the string `word` (e.g. "auto").
    bool number_or_word(const std::string& key, double& out, const std::string& word, double lo,
                        double hi) {
        const toml::node* n = take(key);
        if (!n) return false;
        if (n->is_string()) {
            if (n->value<std::string>().value() == word) return true;
            throw InputError(full(key), show(*n), "a number in [" + shortest(lo) + ", " + shortest(hi) +
                                                      "] or \"" + word + "\"");
        }
        if (!n->is_number()) wrong_type(key, *n, "a number or \"" + word + "\"");
        const double v = as_double(*n);
        check_range(key, v, lo, hi, false, false);
        out = v;
        return false;
    }
    // An integer in [lo, hi] or the string `word` (returns true for the word).
    bool integer_or_word(const std::string& key, int& out, const std::string& word, int lo,
                         int hi) {
        const toml::node* n = tbl_ ? tbl_->get(key) : nullptr;
        if (n && n->is_string()) {
            take(key);
            if (n->value<std::string>().value() == word) return true;
            throw InputError(full(key), show(*n),
                             "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                 "] or \"" + word + "\"");
        }
        integer(key, out, lo, hi);
        return false;
    }
    bool has(const std::string& key) const { return tbl_ && tbl_->get(key); }

    // Every key of the section must have been read.
    void finish(const std::vector<std::string>& known_hint = {}) const {
        if (!tbl_) return;
        for (auto&& [k, v] : *tbl_) {
            const std::string key(k.str());
            if (!used_.count(key)) {
                std::vector<std::string> known(used_all_.begin(), used_all_.end());
                known.insert(known.end(), known_hint.begin(), known_hint.end());
                throw InputError(full(key), show(v),
                                 "no such key in [" + section_ + "]; known keys: " + join(known));
            }
        }
    }

private:
    const toml::node* take(const std::string& key) {
        used_all_.insert(key);
        if (!tbl_) return nullptr;
        const toml::node* n = tbl_->get(key);
        if (n) used_.insert(key);
        return n;
    }
    std::string full(const std::string& key) const { return section_ + "." + key; }
    static std::string one_of(const std::vector<std::string>& allowed) {
        std::vector<std::string> q;
        for (const auto& a : allowed) q.push_back('"' + a + '"');
        return "one of " + join(q);
    }
    [[noreturn]] void wrong_type(const std::string& key, const toml::node& n,
                                 const std::string& want) const {
        throw InputError(full(key), show(n) + " (" + type_name(n) + ")", want);
    }
    void check_range(const std::string& key, double v, double lo, double hi, bool lo_open,
                     bool hi_open) const {
        const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) &&
                        (hi_open ? v < hi : v <= hi);
        if (!ok) {
            std::string range = std::string(lo_open ? "(" : "[") + shortest(lo) + ", " +
                                (hi == kInf ? std::string("inf") : shortest(hi)) +
                                (hi_open || hi == kInf ? ")" : "]");
            throw InputError(full(key), shortest(v), range);
        }
    }

    const toml::table* tbl_;
    std::string section_;
    std::set<std::string> used_, used_all_;
};

const toml::table* section(const toml::table& root, const std::string& name) {
    const toml::node* n = root.get(name);
    if (!n) return nullptr;
    if (!n->is_table()) {
        throw InputError(name, show(*n) + " (" + type_name(*n) + ")", "a table [" + name + "]");
    }
    return n->as_table();
}

std::vector<std::string> g0_name_list() {
    std::vector<std::string> v;
    for (const auto& m : closures::g0_models()) v.emplace_back(m.name);
    return v;
}

void read_sections(const toml::table& root, Scene& s) {
    for (auto&& [k, v] : root) {
        const std::string key(k.str());
        if (std::find(kSections.begin(), kSections.end(), key) == kSections.end()) {
            throw InputError(key, show(v), "a section, one of [" + join(kSections, "], [") + "]");
        }
    }
    {
        SectionReader r(section(root, "scene"), "scene");
        r.string("name", s.scene.name);
        std::string ignored_version;  // written by write_scene_toml; informational
        r.string("version", ignored_version);
        std::vector<std::string> stages = s.scene.stages;
        r.string_list("stages", stages, kStages, false);
        // Canonical run order, whatever order the user wrote.
        s.scene.stages.clear();
        for (const auto& st : kStages) {
            if (std::find(stages.begin(), stages.end(), st) != stages.end()) {
                s.scene.stages.push_back(st);
            }
        }
        r.finish();
    }
    // [derived] (written by write_scene_toml) is recomputed, never read: only its type is checked.
    section(root, "derived");
    {
        auto& p = s.particles;
        SectionReader r(section(root, "particles"), "particles");
        r.number("restitution", p.restitution, 0.0, 1.0, true, false);
        r.number("friction", p.friction, 0.0, 10.0);
        r.number("poisson", p.poisson, 0.0, 0.5, false, true);
        r.number("stiffness", p.stiffness, 0.0, 1e12, true, false);
        r.number("bond_number", p.bond_number, 0.0, 1e4);
        r.number("min_separation", p.min_separation, 0.0, 0.01, true, false);
        r.boolean("clamp_normal", p.clamp_normal);
        r.finish();
    }
    {
        auto& g = s.gas;
        SectionReader r(section(root, "gas"), "gas");
        r.boolean("enabled", g.enabled);
        r.number("stokes", g.stokes, 0.0, 1e8, true, false);
        r.number("density_ratio", g.density_ratio, 0.0, 1.0, true, true);
        r.string("drag", g.drag, {"wen-yu-stokes", "wen-yu"});
        r.finish();
    }
    {
        auto& b = s.box;
        SectionReader r(section(root, "box"), "box");
        r.number3("size", b.size, 2.0);
        r.number("phi_avg", b.phi_avg, 0.0, 0.64, true, true);
        r.number("gravity", b.gravity, 0.0, 1e3);
        r.number("shear_rate", b.shear_rate, -10.0, 10.0);
        r.finish();
    }
    {
        auto& d = s.dem;
        SectionReader r(section(root, "dem"), "dem");
        r.number("dt_factor", d.dt_factor, 0.0, 0.2, true, false);
        d.t_spinup_auto = r.number_or_word("t_spinup", d.t_spinup, "auto", 0.0, 1e7);
        r.number("t_spinup_max", d.t_spinup_max, 0.0, 1e7, true, false);
        d.t_average_auto = r.number_or_word("t_average", d.t_average, "auto", 0.0, 1e7);
        r.number("t_average_min", d.t_average_min, 0.0, 1e7);
        r.number("t_average_max", d.t_average_max, 0.0, 1e7, true, false);
        r.number("t_average_check", d.t_average_check, 0.0, 1e7, true, false);
        if (d.t_average_auto) {
            if (d.t_average_min > d.t_average_max) {
                throw InputError("dem.t_average_min", shortest(d.t_average_min),
                                 "[0, dem.t_average_max = " + shortest(d.t_average_max) + "]");
            }
            d.t_average = d.t_average_max;  // the run's upper bound (steps, progress, memory)
        }
        r.number("snapshot_interval", d.snapshot_interval, 0.0, 1e6, true, false);
        long long seed = static_cast<long long>(d.seed);
        r.integer("seed", seed, 0, std::numeric_limits<long long>::max());
        d.seed = static_cast<unsigned long long>(seed);
        r.number("initial_temperature", d.initial_temperature, 0.0, 1e4);
        r.number("coupling_dz", d.coupling_dz, 0.0, 1e4, true, false);
        r.string("coupling_filter", d.coupling_filter, {"hat", "gaussian"});
        r.number("coupling_width", d.coupling_width, 0.0, 1e4, true, false);
        r.integer("threads", d.threads, 0, 1024);
        r.string("initial_state", d.initial_state, {"random", "plug", "wave"});
        d.realizations_auto = r.integer_or_word("realizations", d.realizations, "auto", 1, 100000);
        r.string("backend", d.backend, {"native", "lammps"});
        // The default follows the backend: the LAMMPS backend writes no checkpoints, so a
        // backend switch alone must not be refused for a default the user never set.
        if (d.backend == "lammps" && !r.has("checkpoint_interval")) d.checkpoint_interval = 0.0;
        r.number("checkpoint_interval", d.checkpoint_interval, 0.0, 1e7);
        r.number("particle_snapshot_interval", d.particle_snapshot_interval, 0.0, 1e7);
        r.number("target_error", d.target_error, 0.0, 1.0, true, false);
        r.finish();
    }
    {
        auto& c = s.coarse;
        SectionReader r(section(root, "coarse"), "coarse");
        r.number("dz", c.dz, 0.0, 1e4, true, false);
        r.integer("subgrid", c.subgrid, 1, 1000);
        c.samples_per_snapshot_set = r.has("samples_per_snapshot");
        r.integer("samples_per_snapshot", c.samples_per_snapshot, 1, 1000);
        r.string_list("observables", c.observables, kObservables, true);
        r.string("stress_weighting", c.stress_weighting, {"line", "point"});
        r.finish();
    }
    {
        auto& t = s.tfm;
        SectionReader r(section(root, "tfm"), "tfm");
        r.string("model", t.model, {"ktgm", "isothermal"});
        r.number("temperature", t.temperature, 0.0, 1e6, true, false);
        r.string("g0", t.g0, g0_name_list());
        r.number("phi_max", t.phi_max, 0.0, 1.0, true, true);
        r.boolean("frictional", t.frictional);
        r.number("frictional_phi_min", t.frictional_phi_min, 0.0, 1.0, false, false);
        r.number("frictional_fr", t.frictional_fr, 0.0, 1e6, false, false);
        r.boolean("gas_production", t.gas_production);
        r.boolean("work_precision", t.work_precision);
        r.integer("cells", t.cells, 8, 1 << 20);
        r.string("integrator", t.integrator, integrator_names());
        r.string("petsc_scheme", t.petsc_scheme, kPetscSchemes);
        t.work_precision_integrators = {tfm_integrator_label(t)};  // default: the scene's own
        r.string_list("work_precision_integrators", t.work_precision_integrators,
                      tfm_integrator_labels(), true);
        r.number("rtol", t.rtol, 0.0, 1.0, true, true);
        r.number("atol", t.atol, 0.0, 1.0, true, true);
        r.number("t_end", t.t_end, 0.0, 1e9, true, false);
        r.number("output_interval", t.output_interval, 0.0, 1e9, true, false);
        r.string("initial_profile", t.initial_profile);
        r.number("perturbation", t.perturbation, 0.0, 1.0, false, true);
        long long seed = static_cast<long long>(t.seed);
        r.integer("seed", seed, 0, std::numeric_limits<long long>::max());
        t.seed = static_cast<unsigned long long>(seed);
        r.finish();
    }
    {
        auto& t = s.stability;
        SectionReader r(section(root, "stability"), "stability");
        r.number("k_min", t.k_min, 0.0, 1e4, true, false);
        r.number("k_max", t.k_max, 0.0, 1e4, true, false);
        r.integer("points", t.points, 2, 1000000);
        r.finish();
    }
    {
        auto& c = s.continuation;
        SectionReader r(section(root, "continuation"), "continuation");
        r.number("lambda_min", c.lambda_min, 0.0, 1e6, true, false);
        r.number("lambda_max", c.lambda_max, 0.0, 1e6, true, false);
        r.integer("max_points", c.max_points, 1, 100000);
        r.number("step", c.step, 0.0, 1e6, true, false);
        r.finish();
    }
    {
        auto& c = s.compare;
        SectionReader r(section(root, "compare"), "compare");
        r.string_list("g0_models", c.g0_models, g0_name_list(), false);
        r.boolean("fits", c.fits);
        r.boolean("closed_loop", c.closed_loop);
        r.string("input", c.input);
        r.finish();
    }
    {
        auto& c = s.report;
        SectionReader r(section(root, "report"), "report");
        r.string_list("formats", c.formats, {"html", "md"}, false);
        r.boolean("png", c.png);
        r.finish();
    }
}

// Cross-key checks: combinations that are each in range but contradict each other.
void check_consistency(const Scene& s) {
    const auto& b = s.box;
    const auto& d = s.dem;
    if (s.scene.has_stage("dem")) {
        // dem.backend = "lammps": what that backend cannot run is refused when the run starts
        // (dem_lammps/lammps_scene_check.cpp), where it is known whether LAMMPS was built in.
        if (d.coupling_dz > b.size[2] / 3.0) {
            throw InputError("dem.coupling_dz", shortest(d.coupling_dz),
                             "(0, box.size[2]/3 = " + shortest(b.size[2] / 3.0) +
                                 "] (at least 3 coupling cells)");
        }
        if (s.coarse.dz > b.size[2] / 2.0) {
            throw InputError("coarse.dz", shortest(s.coarse.dz),
                             "(0, box.size[2]/2 = " + shortest(b.size[2] / 2.0) + "]");
        }
        if (d.coupling_filter == "gaussian" && d.coupling_width > b.size[2] / 4.0) {
            throw InputError("dem.coupling_width", shortest(d.coupling_width),
                             "(0, box.size[2]/4 = " + shortest(b.size[2] / 4.0) + "]");
        }
        if (d.t_average > 0 && d.snapshot_interval > d.t_average) {
            throw InputError("dem.snapshot_interval", shortest(d.snapshot_interval),
                             "(0, dem.t_average = " + shortest(d.t_average) + "]");
        }
        if (d.t_spinup_auto && d.t_spinup_max < 150.0) {
            throw InputError("dem.t_spinup_max", shortest(d.t_spinup_max),
                             "[150, inf) with t_spinup = \"auto\" (three 50-unit windows)");
        }
        if (d.initial_state == "plug" && b.phi_avg >= 0.6) {
            throw InputError("box.phi_avg", shortest(b.phi_avg),
                             "(0, 0.6) with dem.initial_state = \"plug\" (the plug is at 0.60)");
        }
        if (b.phi_avg > 0.62 && d.initial_state == "random") {
            // The relaxation protocol reaches ~0.62 at best; beyond it the start jams.
            throw InputError("box.phi_avg", shortest(b.phi_avg),
                             "(0, 0.62] for a random start (denser packings jam)");
        }
        if (b.shear_rate != 0.0 && s.gas.enabled && s.box.gravity == 0.0) {
            // Allowed: a sheared gas-fluidized bed without gravity is odd but well defined.
        }
    }
    const bool tfm_stage = s.scene.has_stage("tfm") || s.scene.has_stage("stability") ||
                           s.scene.has_stage("continuation");
    if (tfm_stage) {
        if (s.tfm.phi_max <= b.phi_avg) {
            throw InputError("tfm.phi_max", shortest(s.tfm.phi_max),
                             "(box.phi_avg = " + shortest(b.phi_avg) + ", 1)");
        }
        const auto& m = closures::g0_model(s.tfm.g0);
        if (s.tfm.frictional && !(s.tfm.frictional_phi_min < s.tfm.phi_max)) {
            throw InputError("tfm.frictional_phi_min", shortest(s.tfm.frictional_phi_min),
                             "[0, tfm.phi_max = " + shortest(s.tfm.phi_max) + ")");
        }
        if (!m.diverges && !s.tfm.frictional && s.tfm.model == "ktgm") {
            // Carnahan-Starling does not bound phi: allowed, but the integrator checks phi.
        }
        if (s.tfm.output_interval > s.tfm.t_end) {
            throw InputError("tfm.output_interval", shortest(s.tfm.output_interval),
                             "(0, tfm.t_end = " + shortest(s.tfm.t_end) + "]");
        }
    }
    if (s.stability.k_max <= s.stability.k_min) {
        throw InputError("stability.k_max", shortest(s.stability.k_max),
                         "(stability.k_min = " + shortest(s.stability.k_min) + ", inf)");
    }
    if (s.continuation.lambda_max <= s.continuation.lambda_min) {
        throw InputError("continuation.lambda_max", shortest(s.continuation.lambda_max),
                         "(continuation.lambda_min = " + shortest(s.continuation.lambda_min) +
                             ", inf)");
    }
    if (s.scene.has_stage("compare") && !s.scene.has_stage("dem") && s.compare.input.empty()) {
        throw InputError("compare.input", "\"\"",
                         "a results.h5 path when stage \"compare\" runs without stage \"dem\"");
    }
    if (s.scene.has_stage("compare") && s.scene.has_stage("dem") && !s.compare.input.empty()) {
        // Otherwise the comparison would silently read the other file, not this run's DEM.
        throw InputError("compare.input", "\"" + s.compare.input + "\"",
                         "empty when stage \"dem\" runs too (the comparison then reads this "
                         "run's DEM profiles); to compare another run, leave \"dem\" out of "
                         "scene.stages");
    }
    if (s.scene.has_stage("report") && s.scene.stages.size() == 1 && s.compare.input.empty()) {
        throw InputError("scene.stages", "[\"report\"]",
                         "\"report\" together with the stages it reports on, or compare.input "
                         "set (or use `bedwave report DIR` for a finished run)");
    }
}

// Parse an override value as TOML; a bare word that is not TOML is taken as a string.
toml::table parse_value_table(const Override& o) {
    try {
        return toml::parse("v = " + o.value);
    } catch (const toml::parse_error&) {
        toml::table t;
        t.insert("v", o.value);
        return t;
    }
}

void apply_override(toml::table& root, const std::string& key, const toml::node& value) {
    const auto dot = key.find('.');
    const std::string sec = key.substr(0, dot);
    const std::string name = key.substr(dot + 1);
    const std::vector<std::string> settable(kSections.begin(), kSections.end() - 2);
    if (std::find(settable.begin(), settable.end(), sec) == settable.end()) {
        throw InputError("--set " + key, "", "a key section.key with section one of [" +
                                                  join(settable, "], [") + "]");
    }
    toml::node* n = root.get(sec);
    if (!n) {
        root.insert(sec, toml::table{});
        n = root.get(sec);
    }
    if (!n->is_table()) throw InputError(sec, show(*n), "a table [" + sec + "]");
    n->as_table()->insert_or_assign(name, value);
}

toml::table parse_toml(const std::string& text, const std::string& source_name) {
    try {
        return toml::parse(text, source_name);
    } catch (const toml::parse_error& e) {
        std::ostringstream o;
        o << source_name << ":" << e.source().begin.line << ":" << e.source().begin.column
          << ": TOML syntax error: " << e.description();
        throw InputError(o.str());
    }
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError("scene file", '"' + path + '"', "an existing, readable TOML file");
    std::ostringstream o;
    o << in.rdbuf();
    return o.str();
}

Scene scene_from_table(const toml::table& root, const std::string& source_name) {
    Scene s;
    s.source_path = source_name;
    read_sections(root, s);
    derive(s);
    check_consistency(s);
    return s;
}

// Flatten [sweep] into (dotted key, array) pairs: both "box.phi_avg" = [...] (quoted) and
// box.phi_avg = [...] (a dotted key, i.e. a nested table) are accepted.
void flatten_sweep(const toml::table& t, const std::string& prefix,
                   std::vector<std::pair<std::string, const toml::array*>>& out) {
    for (auto&& [k, v] : t) {
        const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
        if (prefix.empty() && key == "mode") continue;  // read by expand()
        if (v.is_table()) {
            flatten_sweep(*v.as_table(), key, out);
        } else if (const toml::array* a = v.as_array()) {
            if (a->empty()) throw InputError("sweep." + key, "[]", "a non-empty list of values");
            if (key.find('.') == std::string::npos) {
                throw InputError("sweep." + key, show(v), "a key of the form section.key");
            }
            out.emplace_back(key, a);
        } else {
            throw InputError("sweep." + key, show(v), "a list of values");
        }
    }
}

std::vector<SweepPoint> expand(const std::string& text, const std::vector<Override>& overrides,
                               const std::string& source_name) {
    toml::table root = parse_toml(text, source_name);
    for (const auto& o : overrides) {
        toml::table vt = parse_value_table(o);
        apply_override(root, o.key, *vt.get("v"));
    }
    std::vector<std::pair<std::string, const toml::array*>> axes;
    toml::table sweep_tbl;
    bool zip = false;  // mode = "zip": the i-th values of every list together
    if (const toml::node* sw = root.get("sweep")) {
        if (!sw->is_table()) throw InputError("sweep", show(*sw), "a table [sweep]");
        sweep_tbl = *sw->as_table();
        root.erase("sweep");
        flatten_sweep(sweep_tbl, "", axes);
        if (const toml::node* m = sweep_tbl.get("mode")) {
            const auto mode = m->value<std::string>();
            if (!mode || (*mode != "product" && *mode != "zip")) {
                throw InputError("sweep.mode", show(*m), "\"product\" or \"zip\"");
            }
            zip = *mode == "zip";
        }
        if (zip) {
            for (const auto& ax : axes) {
                if (ax.second->size() != axes.front().second->size()) {
                    throw InputError("sweep." + ax.first, show(*ax.second),
                                     "a list as long as sweep." + axes.front().first + " (" +
                                         std::to_string(axes.front().second->size()) +
                                         " values) with mode = \"zip\"");
                }
            }
        }
    }
    std::vector<SweepPoint> points;
    std::vector<std::size_t> idx(axes.size(), 0);
    while (true) {
        toml::table point = root;
        SweepPoint p;
        for (std::size_t a = 0; a < axes.size(); ++a) {
            const toml::node& v = *axes[a].second->get(idx[a]);
            apply_override(point, axes[a].first, v);
            const std::string val = show(v);
            p.overrides.push_back({axes[a].first, val});
            if (!p.label.empty()) p.label += ",";
            p.label += axes[a].first + "=" + val;
        }
        try {
            p.scene = scene_from_table(point, source_name);
        } catch (const InputError& e) {
            if (p.label.empty()) throw;
            throw InputError(std::string(e.what()) + " [sweep point " + p.label + "]");
        }
        if (!p.label.empty()) p.scene.scene.name += "[" + p.label + "]";
        points.push_back(std::move(p));
        if (zip) {
            if (axes.empty() || ++idx[0] == axes[0].second->size()) return points;
            for (auto& i : idx) i = idx[0];
            continue;
        }
        // Next index (last axis fastest).
        std::size_t a = axes.size();
        while (a > 0) {
            --a;
            if (++idx[a] < axes[a].second->size()) break;
            idx[a] = 0;
            if (a == 0) return points;
        }
        if (axes.empty()) return points;
    }
}

}  // namespace

bool SceneSection::has_stage(const std::string& st) const {
    return std::find(stages.begin(), stages.end(), st) != stages.end();
}

bool CoarseConfig::wants(const std::string& o) const {
    return std::find(observables.begin(), observables.end(), o) != observables.end();
}

Override parse_override(const std::string& text) {
    const auto eq = text.find('=');
    const std::string want = "section.key=value (e.g. box.phi_avg=0.5)";
    if (eq == std::string::npos || eq == 0) throw InputError("--set", '"' + text + '"', want);
    Override o{text.substr(0, eq), text.substr(eq + 1)};
    const auto dot = o.key.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == o.key.size()) {
        throw InputError("--set", '"' + text + '"', want);
    }
    if (o.value.empty()) throw InputError("--set " + o.key, "(empty)", "a value: " + want);
    return o;
}

namespace {

// Refuse a DEM box the machine cannot hold, before anything is allocated (a box of 1e4^3 would
// otherwise start and die in std::bad_alloc). kDemBytesPerParticle is twice the native engine's
// measured marginal peak memory with every observer on (the quickstart scene in cubic boxes of
// 30 and 50: 22689 -> 105042 particles, 59 -> 111 MB resident, 630 bytes per particle:
// particle arrays, the full Verlet list with its skin, the contact list and history, checkpoint
// and snapshot copies); the factor 2 covers denser lists in a plug. Particle indices are 32-bit,
// which bounds N independently of the memory.
constexpr double kDemBytesPerParticle = 1200.0;
constexpr long long kDemMaxParticles = 2'000'000'000LL;

double physical_memory_bytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : kInf;
}

std::string gib(double bytes) { return rounded(bytes / (1024.0 * 1024.0 * 1024.0), 3) + " GiB"; }

void check_dem_fits_in_memory(const BoxConfig& b, long long particles) {
    std::string size = "[";  // (built by appends: GCC 12 warns falsely on "[" + std::string)
    size += shortest(b.size[0]);
    size += ", ";
    size += shortest(b.size[1]);
    size += ", ";
    size += shortest(b.size[2]);
    size += "]";
    const double need = kDemBytesPerParticle * static_cast<double>(particles);
    const double have = physical_memory_bytes();
    if (particles > kDemMaxParticles || need > have) {
        throw InputError("box.size", size,
                         "a box whose N = " + std::to_string(particles) +
                             " particles fit this machine: they need about " + gib(need) +
                             " (" + shortest(kDemBytesPerParticle) + " bytes each), the machine has " +
                             gib(have) + ", and N may be at most " +
                             std::to_string(std::min<long long>(
                                 kDemMaxParticles,
                                 static_cast<long long>(have / kDemBytesPerParticle))));
    }
}

}  // namespace

void derive(Scene& s) {
    auto& d = s.derived;
    const auto& p = s.particles;
    // The DEM's own formulas (core/contact_formulas.hpp), so [derived] is what the run uses.
    d.mass = contact::kMass;
    d.m_eff = contact::kReducedMass;
    d.inertia = contact::kInertia;
    d.gamma_n = contact::damping_for_restitution(p.stiffness, p.restitution);
    d.k_t = contact::tangential_stiffness(p.stiffness, p.poisson);
    d.t_collision = contact::collision_time(p.stiffness, d.gamma_n);
    d.dt = contact::time_step(s.dem.dt_factor, d.t_collision);
    if (s.scene.has_stage("dem")) {
        // Every sample on its own step (the run counts snapshots in whole steps, dem/run.cpp).
        const long long snap_steps = std::max<long long>(1, std::llround(s.dem.snapshot_interval / d.dt));
        if (!s.coarse.samples_per_snapshot_set)
            s.coarse.samples_per_snapshot =
                static_cast<int>(std::min<long long>(s.coarse.samples_per_snapshot, snap_steps));
        if (s.coarse.samples_per_snapshot > snap_steps) {
            throw InputError("coarse.samples_per_snapshot", std::to_string(s.coarse.samples_per_snapshot),
                             "[1, " + std::to_string(snap_steps) +
                                 "] (the steps in one dem.snapshot_interval)");
        }
    }
    const double V = s.box.volume();
    d.particles = contact::particle_count(s.box.size, s.box.phi_avg);
    if (d.particles < 2 && s.scene.has_stage("dem")) {
        throw InputError("box.phi_avg", shortest(s.box.phi_avg),
                         "a value giving at least 2 particles in the box (N = " +
                             std::to_string(d.particles) + ")");
    }
    if (s.scene.has_stage("dem")) check_dem_fits_in_memory(s.box, d.particles);
    d.phi_actual = static_cast<double>(d.particles) * d.mass / V;
    const double t_run = (s.dem.t_spinup_auto ? s.dem.t_spinup_max : s.dem.t_spinup) +
                         s.dem.t_average;
    d.steps = static_cast<long long>(std::ceil(t_run / d.dt - 1e-9));
    d.superficial_velocity_uniform =
        closures::uniform_superficial_velocity(d.phi_actual, s.gas.stokes);
    d.cohesion_cutoff = p.bond_number > 0.0 ? 100.0 * p.min_separation : 0.0;
}

Scene parse_scene_string(const std::string& toml_text, const std::vector<Override>& overrides,
                         const std::string& source_name) {
    toml::table root = parse_toml(toml_text, source_name);
    if (root.get("sweep")) {
        throw InputError("sweep", "a [sweep] table",
                         "no [sweep] here: this scene describes several runs (expand_sweep)");
    }
    for (const auto& o : overrides) {
        toml::table vt = parse_value_table(o);
        apply_override(root, o.key, *vt.get("v"));
    }
    return scene_from_table(root, source_name);
}

Scene parse_scene_file(const std::string& path, const std::vector<Override>& overrides) {
    return parse_scene_string(read_file(path), overrides, path);
}

std::vector<SweepPoint> expand_sweep_string(const std::string& toml_text,
                                            const std::vector<Override>& overrides,
                                            const std::string& source_name) {
    return expand(toml_text, overrides, source_name);
}

std::vector<SweepPoint> expand_sweep_file(const std::string& path,
                                          const std::vector<Override>& overrides) {
    return expand(read_file(path), overrides, path);
}

namespace {

// One TOML value as text. Strings (and string arrays) go through toml++'s formatter, which owns
// the escaping. Floats are written in their shortest round-trip form (toml++ as packaged by
// Debian prints 17 significant digits, 0.1 as 0.10000000000000001, which nobody wants to read
// in a scene file), always with a '.', 'e', "inf" or "nan" so they read back as floats.
std::string toml_text(const toml::node& n) {
    if (const auto* f = n.as_floating_point()) {
        std::string t = shortest(f->get());
        if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
        return t;
    }
    if (const auto* a = n.as_array()) {
        std::string t = "[";
        for (std::size_t i = 0; i < a->size(); ++i) t += (i ? ", " : "") + toml_text(*a->get(i));
        return t + "]";
    }
    std::ostringstream o;
    o << toml::toml_formatter{n, toml::toml_formatter::default_flags &
                                     ~toml::format_flags::allow_literal_strings};
    return o.str();
}

// The sections of `root` in the scene's section order (kSections), keys sorted within each.
void write_sections(std::ostream& o, const toml::table& root) {
    for (const auto& name : kSections) {
        const toml::table* t = root.get_as<toml::table>(name);
        if (!t) continue;
        o << "[" << name << "]\n";
        for (auto&& [k, v] : *t) o << k.str() << " = " << toml_text(v) << "\n";
        o << "\n";
    }
}

}  // namespace

const std::vector<std::string>& tfm_integrator_labels() {
    static const std::vector<std::string> labels = [] {
        std::vector<std::string> v;
        for (const auto& [name, schemes] : kIntegrators) {
            if (schemes.empty()) v.push_back(name);
            for (const auto& sc : schemes) v.push_back(name + "-" + sc);
        }
        return v;
    }();
    return labels;
}

std::string tfm_integrator_label(const TfmConfig& t) {
    for (const auto& [name, schemes] : kIntegrators)
        if (name == t.integrator) return schemes.empty() ? name : name + "-" + t.petsc_scheme;
    return t.integrator;
}

void set_tfm_integrator(TfmConfig& t, const std::string& label, const std::string& key) {
    for (const auto& [name, schemes] : kIntegrators) {
        if (schemes.empty() && label == name) {
            t.integrator = name;
            return;
        }
        for (const auto& sc : schemes) {
            if (label != name + "-" + sc) continue;
            t.integrator = name;
            t.petsc_scheme = sc;
            return;
        }
    }
    throw InputError(key, '"' + label + '"', "one of " + join(tfm_integrator_labels()));
}

std::string write_scene_toml(const Scene& s) {
    // One toml::table holds every key; write_sections() prints it in section order with keys
    // sorted, strings escaped by toml++. [derived] is written on its own, after its comment.
    const auto strings = [](const std::vector<std::string>& v) {
        toml::array a;
        for (const auto& x : v) a.push_back(x);
        return a;
    };
    const auto integer = [](auto i) { return static_cast<std::int64_t>(i); };
    const auto& p = s.particles;
    const auto& g = s.gas;
    const auto& bx = s.box;
    const auto& d = s.dem;
    const auto& c = s.coarse;
    const auto& t = s.tfm;
    const auto& st = s.stability;
    const auto& ct = s.continuation;
    const auto& cm = s.compare;
    toml::table dem{{"dt_factor", d.dt_factor},
                    {"t_spinup_max", d.t_spinup_max},
                    {"t_average_min", d.t_average_min},
                    {"t_average_max", d.t_average_max},
                    {"t_average_check", d.t_average_check},
                    {"snapshot_interval", d.snapshot_interval},
                    {"seed", integer(d.seed)},
                    {"initial_temperature", d.initial_temperature},
                    {"coupling_dz", d.coupling_dz},
                    {"coupling_filter", d.coupling_filter},
                    {"coupling_width", d.coupling_width},
                    {"threads", integer(d.threads)},
                    {"initial_state", d.initial_state},

                    {"backend", d.backend},
                    {"checkpoint_interval", d.checkpoint_interval},
                    {"particle_snapshot_interval", d.particle_snapshot_interval},
                    {"target_error", d.target_error}};
    if (d.t_average_auto) {
        dem.insert("t_average", "auto");
    } else {
        dem.insert("t_average", d.t_average);
    }
    if (d.realizations_auto) {
        dem.insert("realizations", "auto");
    } else {
        dem.insert("realizations", integer(d.realizations));
    }
    if (d.t_spinup_auto) {
        dem.insert("t_spinup", "auto");
    } else {
        dem.insert("t_spinup", d.t_spinup);
    }
    const toml::table scene{
        {"scene", toml::table{{"name", s.scene.name},
                              {"stages", strings(s.scene.stages)},
                              {"version", std::string(version())}}},
        {"particles", toml::table{{"restitution", p.restitution},
                                  {"friction", p.friction},
                                  {"poisson", p.poisson},
                                  {"stiffness", p.stiffness},
                                  {"bond_number", p.bond_number},
                                  {"min_separation", p.min_separation},
                                  {"clamp_normal", p.clamp_normal}}},
        {"gas", toml::table{{"enabled", g.enabled},
                            {"stokes", g.stokes},
                            {"density_ratio", g.density_ratio},
                            {"drag", g.drag}}},
        {"box", toml::table{{"size", toml::array{bx.size[0], bx.size[1], bx.size[2]}},
                            {"phi_avg", bx.phi_avg},
                            {"gravity", bx.gravity},
                            {"shear_rate", bx.shear_rate}}},
        {"dem", dem},
        {"coarse", toml::table{{"dz", c.dz},
                               {"subgrid", integer(c.subgrid)},
                               {"samples_per_snapshot", integer(c.samples_per_snapshot)},
                               {"observables", strings(c.observables)},
                               {"stress_weighting", c.stress_weighting}}},
        {"tfm", toml::table{{"model", t.model},
                            {"temperature", t.temperature},
                            {"g0", t.g0},
                            {"phi_max", t.phi_max},
                            {"frictional", t.frictional},
                            {"frictional_phi_min", t.frictional_phi_min},
                            {"frictional_fr", t.frictional_fr},
                            {"gas_production", t.gas_production},
                            {"work_precision", t.work_precision},
                            {"work_precision_integrators", strings(t.work_precision_integrators)},
                            {"cells", integer(t.cells)},
                            {"integrator", t.integrator},
                            {"petsc_scheme", t.petsc_scheme},
                            {"rtol", t.rtol},
                            {"atol", t.atol},
                            {"t_end", t.t_end},
                            {"output_interval", t.output_interval},
                            {"initial_profile", t.initial_profile},
                            {"perturbation", t.perturbation},
                            {"seed", integer(t.seed)}}},
        {"stability", toml::table{{"k_min", st.k_min},
                                  {"k_max", st.k_max},
                                  {"points", integer(st.points)}}},
        {"continuation", toml::table{{"lambda_min", ct.lambda_min},
                                     {"lambda_max", ct.lambda_max},
                                     {"max_points", integer(ct.max_points)},
                                     {"step", ct.step}}},
        {"compare", toml::table{{"g0_models", strings(cm.g0_models)},
                                {"fits", cm.fits},
                                {"closed_loop", cm.closed_loop},
                                {"input", cm.input}}},
        {"report", toml::table{{"formats", strings(s.report.formats)}, {"png", s.report.png}}},
    };
    const auto& dv = s.derived;
    const toml::table derived{
        {"derived", toml::table{{"mass", dv.mass},
                                {"m_eff", dv.m_eff},
                                {"inertia", dv.inertia},
                                {"gamma_n", dv.gamma_n},
                                {"k_t", dv.k_t},
                                {"t_collision", dv.t_collision},
                                {"dt", dv.dt},
                                {"particles", integer(dv.particles)},
                                {"phi_actual", dv.phi_actual},
                                {"steps", integer(dv.steps)},
                                {"superficial_velocity_uniform", dv.superficial_velocity_uniform},
                                {"cohesion_cutoff", dv.cohesion_cutoff}}}};
    std::ostringstream o;
    o << "# Effective scene written by bedwave " << version() << "\n";
    o << "# (every key with its value in force; [derived] is computed, not read)\n\n";
    write_sections(o, scene);
    o << "# Computed by bedwave from the keys above; ignored (recomputed) when read back.\n";
    write_sections(o, derived);
    return o.str();
}

}  // namespace bedwave
