// Scene parsing, overrides, sweeps, cross-key validation and derived values (SPEC section 6).
// The keys themselves (read, range checks, writer, docs) are the schema's:
// core/scene_schema.cpp, read and written in core/scene_toml.cpp.
#include "core/scene.hpp"

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "closures/drag.hpp"
#include "closures/g0.hpp"
#include "core/contact_formulas.hpp"
#include "core/errors.hpp"
#include "core/format.hpp"
#include "core/scene_schema.hpp"
#include "core/scene_toml.hpp"
#include "core/version.hpp"

namespace bedwave {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using scene_toml::join;
using scene_toml::show;

// The sections a scene file may hold, in file order: the schema's, [sweep] (expanded by
// expand()) and [derived] (written by write_scene_toml, recomputed when read).
const std::vector<std::string>& section_names() {
    static const std::vector<std::string> v = [] {
        std::vector<std::string> n;
        for (const auto& sec : schema::scene_schema()) n.push_back(sec.name);
        n.push_back("sweep");
        n.push_back(schema::derived_schema().name);
        return n;
    }();
    return v;
}

// Cross-key checks: combinations that are each in range but contradict each other. Each is a
// hook on the row of the key it names (.constrained in core/scene_schema.cpp), run in table
// order. (dem.backend = "lammps": what that backend cannot run is refused when the run starts,
// dem_lammps/lammps_scene_check.cpp, where it is known whether LAMMPS was built in.)
void check_consistency(const Scene& s) {
    for (const auto& sec : schema::scene_schema())
        for (const auto& k : sec.keys)
            if (k.cross_check) k.cross_check(s);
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
    const std::vector<std::string> settable(section_names().begin(), section_names().end() - 2);
    if (std::find(settable.begin(), settable.end(), sec) == settable.end()) {
        throw InputError("--set " + key, "",
                         "a key section.key with section one of [" + join(settable, "], [") + "]");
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
    for (auto&& [k, v] : root) {
        const std::string key(k.str());
        const auto& known = section_names();
        if (std::find(known.begin(), known.end(), key) == known.end()) {
            throw InputError(key, show(v), "a section, one of [" + join(known, "], [") + "]");
        }
    }
    // [derived] (written by write_scene_toml) is recomputed, never read: only its type is checked.
    scene_toml::section(root, schema::derived_schema().name);
    scene_toml::read_sections(root, s);
    derive(s);
    check_consistency(s);
    return s;
}

// Flatten [sweep] into (dotted key, array) pairs: both "box.phi_avg" = [...] (quoted) and
// box.phi_avg = [...] (a dotted key, i.e. a nested table) are accepted.
void flatten_sweep(const toml::table& t, const std::string& prefix,
                   std::vector<std::pair<std::string, const toml::array*>>& out) {
    for (auto&& [k, v] : t) {
        const std::string key =
            prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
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
        // A --set of a swept key would be overwritten by every point without a word.
        for (const auto& o : overrides)
            for (const auto& ax : axes)
                if (o.key == ax.first)
                    throw InputError("--set " + o.key, o.value,
                                     "a key that [sweep] does not sweep: every point sets " +
                                         o.key + " to its value of " + show(*ax.second) +
                                         "; change the list in the scene's [sweep] instead");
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

std::string gib(double bytes) {
    return rounded(bytes / (1024.0 * 1024.0 * 1024.0), 3) + " GiB";
}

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
        throw InputError(
            "box.size", size,
            "a box whose N = " + std::to_string(particles) +
                " particles fit this machine: they need about " + gib(need) + " (" +
                shortest(kDemBytesPerParticle) + " bytes each), the machine has " + gib(have) +
                ", and N may be at most " +
                std::to_string(std::min<long long>(
                    kDemMaxParticles, static_cast<long long>(have / kDemBytesPerParticle))));
    }
}

}  // namespace

int samples_per_snapshot(int requested, bool set, long long snapshot_steps) {
    if (!set) return static_cast<int>(std::min<long long>(requested, snapshot_steps));
    if (requested > snapshot_steps) {
        std::string range = "[1, ";
        range += std::to_string(snapshot_steps);
        range += "] (the steps in one dem.snapshot_interval)";
        throw InputError("coarse.samples_per_snapshot", std::to_string(requested), range);
    }
    return requested;
}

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
        const long long snap_steps =
            std::max<long long>(1, std::llround(s.dem.snapshot_interval / d.dt));
        s.coarse.samples_per_snapshot = samples_per_snapshot(
            s.coarse.samples_per_snapshot, s.coarse.samples_per_snapshot_set, snap_steps);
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
    d.t_run = (s.dem.t_spinup_auto ? s.dem.t_spinup_max : s.dem.t_spinup) + s.dem.t_average;
    d.steps = static_cast<long long>(std::ceil(d.t_run / d.dt - 1e-9));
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

namespace {}  // namespace

std::string write_scene_toml(const Scene& s) {
    // The schema's sections, then [derived] on its own after its comment; keys sorted within
    // each section, strings escaped by toml++, floats in their shortest form.
    std::vector<std::string> order;
    for (const auto& sec : schema::scene_schema()) order.push_back(sec.name);
    std::ostringstream o;
    o << "# Effective scene written by bedwave " << version() << "\n";
    o << "# (every key with its value in force; [derived] is computed, not read)\n\n";
    scene_toml::write_sections(o, scene_toml::sections_table(s), order);
    o << "# Computed by bedwave from the keys above; ignored (recomputed) when read back.\n";
    scene_toml::write_sections(o, scene_toml::derived_table(s), {schema::derived_schema().name});
    return o.str();
}

}  // namespace bedwave
