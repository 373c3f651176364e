// The scene schema (see scene_schema.hpp): one table per section, in the order the keys are
// read, which is the order of docs/scenes.md. A key's row is the only place that names it,
// bounds it and says what it means; the struct in scene.hpp holds its default.
//
// How to add a key: one row in its section below (a field with its default in scene.hpp), then
// `bedwave scene-docs > docs/scenes.md`. Plain values need nothing else. Hooks, for keys that
// are not plain values: .or_word("auto", flag) (a number or a word), .given_flag(flag) (was it
// set), .default_from(f, doc) (a default that follows another key), .constrained(doc, check)
// (a range that depends on other keys: check runs once the whole scene is read and derived,
// check_consistency() in core/scene.cpp); a section's after_read ties its keys together.
#include "core/scene_schema.hpp"

#include <algorithm>

#include "closures/drag.hpp"
#include "closures/g0.hpp"
#include "core/errors.hpp"
#include "core/format.hpp"
#include "core/scene_toml.hpp"
#include "core/version.hpp"

namespace bedwave {

namespace {

// The time integrators of the two-fluid model (continuum/integrator.hpp make_integrator) and the
// schemes of each; tfm_integrator_labels() is derived from this table.
const std::vector<std::pair<std::string, std::vector<std::string>>> kIntegrators = {
    {"ida", {}}, {"petsc", {"bdf", "arkimex"}}};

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
    throw InputError(key, '"' + label + '"', "one of " + scene_toml::join(tfm_integrator_labels()));
}

namespace schema {

namespace {

Key row(std::string key, Member m, Bounds b, std::string meaning) {
    Key k;
    k.key = std::move(key);
    k.member = std::move(m);
    k.bounds = b;
    k.meaning = std::move(meaning);
    return k;
}

// Fixed lists of words that have no registry elsewhere: the scene is where they are defined.
Names fixed(std::vector<std::string> v) {
    return [v = std::move(v)] { return v; };
}

const std::vector<std::string> kStages = {"dem",          "tfm",     "stability",
                                          "continuation", "compare", "report"};

// Names from the registries.
std::vector<std::string> g0_names() {
    std::vector<std::string> v;
    for (const auto& m : closures::g0_models()) v.emplace_back(m.name);
    return v;
}
std::vector<std::string> integrator_names() {
    std::vector<std::string> v;
    for (const auto& [name, schemes] : kIntegrators) v.push_back(name);
    return v;
}
std::vector<std::string> petsc_schemes() {
    for (const auto& [name, schemes] : kIntegrators)
        if (name == "petsc") return schemes;
    return {};
}

// The stages that run the two-fluid model.
bool tfm_stages(const Scene& s) {
    return s.scene.has_stage("tfm") || s.scene.has_stage("stability") ||
           s.scene.has_stage("continuation");
}

// A length refused above box.size[2]/n (the DEM's grids need n cells in the box).
void at_most_box_fraction(const std::string& key, double v, const Scene& s, int n,
                          const std::string& why) {
    const double lz = s.box.size[2], most = lz / static_cast<double>(n);
    if (v > most)
        throw InputError(
            key, shortest(v),
            "(0, box.size[2]/" + std::to_string(n) + " = " + shortest(most) + "]" + why);
}

// ---- section-level hooks ---------------------------------------------------------------
// The stages run in the canonical order, whatever order the user wrote.
void canonical_stage_order(Scene& s) {
    const std::vector<std::string> given = s.scene.stages;
    s.scene.stages.clear();
    for (const auto& st : kStages)
        if (std::find(given.begin(), given.end(), st) != given.end()) s.scene.stages.push_back(st);
}

// t_average = "auto": t_average_min <= t_average_max, and t_average then holds the maximum
// (the run's upper bound: steps, progress, memory).
void average_auto_bounds(Scene& s) {
    auto& d = s.dem;
    if (!d.t_average_auto) return;
    if (d.t_average_min > d.t_average_max) {
        throw InputError("dem.t_average_min", shortest(d.t_average_min),
                         "[0, dem.t_average_max = " + shortest(d.t_average_max) + "]");
    }
    d.t_average = d.t_average_max;
}

std::vector<Section> make_schema() {
    using P = ParticlesConfig;
    using G = GasConfig;
    using B = BoxConfig;
    using D = DemConfig;
    using C = CoarseConfig;
    using T = TfmConfig;
    using St = StabilityConfig;
    using Ct = ContinuationConfig;
    using Cm = CompareConfig;
    using R = ReportConfig;
    const auto p = [](auto m) { return at(&Scene::particles, m); };
    const auto g = [](auto m) { return at(&Scene::gas, m); };
    const auto b = [](auto m) { return at(&Scene::box, m); };
    const auto d = [](auto m) { return at(&Scene::dem, m); };
    const auto c = [](auto m) { return at(&Scene::coarse, m); };
    const auto t = [](auto m) { return at(&Scene::tfm, m); };
    std::vector<Section> v;

    Key version = text(
        "version",
        [](Scene&) -> std::string& {
            thread_local std::string ignored;  // read (type-checked) and thrown away
            return ignored;
        },
        "the bedwave that wrote the effective scene (informational, not read)");
    version.written_as = [] { return std::string(bedwave::version()); };
    version.default_doc = "the version of the bedwave that writes it";
    v.push_back({"scene",
                 {text("name", at(&Scene::scene, &SceneSection::name),
                       "the run's name (default output directory runs/<name>)"),
                  std::move(version),
                  words("stages", at(&Scene::scene, &SceneSection::stages), fixed(kStages),
                        "the stages to run; they run in the order of the allowed list, whatever "
                        "the order written")
                      .constrained("[\"report\"] alone only with compare.input set",
                                   [](const Scene& s) {
                                       if (s.scene.has_stage("report") &&
                                           s.scene.stages.size() == 1 && s.compare.input.empty())
                                           throw InputError(
                                               "scene.stages", "[\"report\"]",
                                               "\"report\" together with the stages it "
                                               "reports on, or compare.input set (or use "
                                               "`bedwave report DIR` for a finished run)");
                                   })},
                 canonical_stage_order,
                 ""});

    v.push_back(
        {"particles",
         {number("restitution", p(&P::restitution), open_closed(0, 1),
                 "normal coefficient of restitution e (exact for the linear law)"),
          number("friction", p(&P::friction), closed(0, 10),
                 "Coulomb mu; 0 switches the tangential law off"),
          number("poisson", p(&P::poisson), closed_open(0, 0.5),
                 "nu_P, gives k_t = 2 k_n (1 - nu_P)/(2 - nu_P)"),
          number("stiffness", p(&P::stiffness), open_closed(0, 1e12), "k_n / (rho_s g d_p^2)"),
          number("bond_number", p(&P::bond_number), closed(0, 1e4),
                 "Bo, van der Waals force at contact / weight; 0 = no cohesion"),
          number("min_separation", p(&P::min_separation), open_closed(0, 0.01),
                 "delta = delta*/d_p"),
          flag("clamp_normal", p(&P::clamp_normal), "clamp F_n at 0 (e then no longer exact)")},
         {},
         ""});

    v.push_back({"gas",
                 {flag("enabled", g(&G::enabled), "false: no gas at all"),
                  number("stokes", g(&G::stokes), open_closed(0, 1e8),
                         "St = rho_s g^(1/2) d_p^(3/2) / mu_g"),
                  number("density_ratio", g(&G::density_ratio), open(0, 1),
                         "rho_g/rho_s, only for drag = \"wen-yu\""),
                  word("drag", g(&G::drag), closures::drag_names,
                       "the drag law (closures/drag.hpp): \"wen-yu-stokes\" the Re -> 0 limit, "
                       "\"wen-yu\" finite Re (Rowe's C_D)")},
                 {},
                 ""});

    v.push_back(
        {"box",
         {vector3("size", b(&B::size), 2.0, "Lx, Ly, Lz; Lz is also the two-fluid domain length"),
          number("phi_avg", b(&B::phi_avg), open(0, 0.64),
                 "N = round(phi_avg V/(pi/6)); the actual phi is in [derived]")
              .constrained("< 0.6 with dem.initial_state = \"plug\", <= 0.62 with "
                           "\"random\"; at least 2 particles",
                           [](const Scene& s) {
                               if (!s.scene.has_stage("dem")) return;
                               const double phi = s.box.phi_avg;
                               if (s.dem.initial_state == "plug" && phi >= 0.6)
                                   throw InputError("box.phi_avg", shortest(phi),
                                                    "(0, 0.6) with dem.initial_state = \"plug\" "
                                                    "(the plug is at 0.60)");
                               // The relaxation protocol reaches ~0.62 at best; beyond it the
                               // start jams.
                               if (phi > 0.62 && s.dem.initial_state == "random")
                                   throw InputError("box.phi_avg", shortest(phi),
                                                    "(0, 0.62] for a random start (denser "
                                                    "packings jam)");
                           }),
          number("gravity", b(&B::gravity), closed(0, 1e3), "|g|, pointing to -z"),
          number("shear_rate", b(&B::shear_rate), closed(-10, 10), "Lees-Edwards du_x/dy")},
         {},
         ""});

    v.push_back(
        {"dem",
         {number("dt_factor", d(&D::dt_factor), open_closed(0, 0.2), "dt = dt_factor t_c"),
          number("t_spinup", d(&D::t_spinup), closed(0, 1e7),
                 "spin-up before averaging; \"auto\": until the dominant mode is stationary "
                 "(SPEC 2.6), at most t_spinup_max")
              .or_word("auto", d(&D::t_spinup_auto)),
          number("t_spinup_max", d(&D::t_spinup_max), open_closed(0, 1e7),
                 "upper bound of the automatic spin-up")
              .constrained(">= 150 with t_spinup = \"auto\"",
                           [](const Scene& s) {
                               const auto& dm = s.dem;
                               if (s.scene.has_stage("dem") && dm.t_spinup_auto &&
                                   dm.t_spinup_max < 150.0)
                                   throw InputError("dem.t_spinup_max", shortest(dm.t_spinup_max),
                                                    "[150, inf) with t_spinup = \"auto\" (three "
                                                    "50-unit windows)");
                           }),
          number("t_average", d(&D::t_average), closed(0, 1e7),
                 "averaging window; \"auto\": average until the relative standard error of "
                 "speed, amplitude and plateau is at most `target_error` (each of R "
                 "realizations to `target_error` sqrt(R)), checked every `t_average_check`, "
                 "between `t_average_min` and `t_average_max` (a pattern that does not travel, "
                 "`dem.wave.travelling` false, is not held to it on its speed); summary "
                 "`dem.t_average_auto` says whether it got there (native backend only)")
              .or_word("auto", d(&D::t_average_auto)),
          number("t_average_min", d(&D::t_average_min), closed(0, 1e7),
                 "with t_average = \"auto\": the least averaging time")
              .constrained("<= t_average_max with t_average = \"auto\""),
          number("t_average_max", d(&D::t_average_max), open_closed(0, 1e7),
                 "with t_average = \"auto\": the most; a run that stops here says so"),
          number("t_average_check", d(&D::t_average_check), open_closed(0, 1e7),
                 "with t_average = \"auto\": time between checks of the errors"),
          number("snapshot_interval", d(&D::snapshot_interval), open_closed(0, 1e6),
                 "observers and time series")
              .constrained("<= dem.t_average",
                           [](const Scene& s) {
                               const auto& dm = s.dem;
                               if (s.scene.has_stage("dem") && dm.t_average > 0 &&
                                   dm.snapshot_interval > dm.t_average)
                                   throw InputError(
                                       "dem.snapshot_interval", shortest(dm.snapshot_interval),
                                       "(0, dem.t_average = " + shortest(dm.t_average) + "]");
                           }),
          integer("seed", d(&D::seed), integers(0), "random seed of the initial state"),
          number("initial_temperature", d(&D::initial_temperature), closed(0, 1e4),
                 "Gaussian velocities"),
          number("coupling_dz", d(&D::coupling_dz), open_closed(0, 1e4),
                 "coupling grid spacing (rounded to fit Lz)")
              .constrained("<= box.size[2]/3 (at least 3 coupling cells)",
                           [](const Scene& s) {
                               if (s.scene.has_stage("dem"))
                                   at_most_box_fraction("dem.coupling_dz", s.dem.coupling_dz, s, 3,
                                                        " (at least 3 coupling cells)");
                           }),
          word("coupling_filter", d(&D::coupling_filter), fixed({"hat", "gaussian"}),
               "\"hat\": cloud-in-cell on the coupling grid; \"gaussian\": of standard "
               "deviation coupling_width"),
          number("coupling_width", d(&D::coupling_width), open_closed(0, 1e4),
                 "Gaussian standard deviation (grid spacing width/4)")
              .constrained("<= box.size[2]/4 with coupling_filter = \"gaussian\"",
                           [](const Scene& s) {
                               if (s.scene.has_stage("dem") && s.dem.coupling_filter == "gaussian")
                                   at_most_box_fraction("dem.coupling_width", s.dem.coupling_width,
                                                        s, 4, "");
                           }),
          integer("coupling_steps", d(&D::coupling_steps), integers(1, 1000),
                  "the gas passes every this many steps (between them the drag coefficients "
                  "and u_s(z_p) are held, U_s is solved with the current velocities, so the "
                  "total gas force stays N m g); 1 = every step; must divide the steps of "
                  "dem.snapshot_interval; native backend only")
              .constrained("divides the steps of dem.snapshot_interval",
                           [](const Scene& s) {
                               const int k = s.dem.coupling_steps;
                               if (!s.scene.has_stage("dem") || k == 1) return;
                               // A snapshot (where checkpoints are written) then ends a gas
                               // cycle, so a resumed run starts with the gas passes.
                               const long long snap = std::max<long long>(
                                   1, std::llround(s.dem.snapshot_interval / s.derived.dt));
                               if (snap % k != 0)
                                   throw InputError("dem.coupling_steps", std::to_string(k),
                                                    "a divisor of " + std::to_string(snap) +
                                                        ", the steps of dem.snapshot_interval = " +
                                                        shortest(s.dem.snapshot_interval) +
                                                        " at dt = " + shortest(s.derived.dt));
                           }),
          integer("threads", d(&D::threads), integers(0, 1024),
                  "0 = auto: all cores, but at least 1000 particles per thread (small boxes "
                  "run as fast on one); any count gives bit-identical results"),
          word("initial_state", d(&D::initial_state), fixed({"random", "plug", "wave"}),
               "\"plug\" needs phi_avg < 0.6; \"random\" phi_avg <= 0.62"),
          integer("realizations", d(&D::realizations), integers(1, 100000),
                  "independent seeds averaged together; \"auto\": as many side by side as the "
                  "machine has cores when the box is below 20000 particles (threads do not pay "
                  "there), else 1; in a sweep each point gets its own and the points run side "
                  "by side (pipeline/realizations_auto.hpp; the choice is logged and in "
                  "summary `dem.realizations_choice`)")
              .or_word("auto", d(&D::realizations_auto)),
          word("backend", d(&D::backend), fixed({"native", "lammps"}),
               "\"lammps\" needs liblammps-dev; a sheared LAMMPS run writes no checkpoints: "
               "docs/lammps_backend.md"),
          number("checkpoint_interval", d(&D::checkpoint_interval), closed(0, 1e7),
                 "time units between checkpoints; 0 = only at exit/signal"),
          number("particle_snapshot_interval", d(&D::particle_snapshot_interval), closed(0, 1e7),
                 "particle dumps (HDF5 + XDMF); 0 = none"),
          number("target_error", d(&D::target_error), open_closed(0, 1),
                 "relative standard error wanted on the wave speed, amplitude and plateau: "
                 "`dem.convergence` projects the averaging and wall time to reach it"),
          integer("time_windows", d(&D::time_windows), integers(1, 100),
                  "the averaging window cut into this many consecutive parts, each with the "
                  "wave numbers and their standard errors (summary `dem.windows`, results "
                  "/dem/windows, a figure in the report): whether the wave still changes, and "
                  "towards what; each part should hold a few blocks (dem.errors.block_time); "
                  "1 = none")},
         average_auto_bounds,
         ""});

    v.push_back(
        {"coarse",
         {number("dz", c(&C::dz), open_closed(0, 1e4), "coarse-graining bin width")
              .constrained("<= box.size[2]/2",
                           [](const Scene& s) {
                               if (s.scene.has_stage("dem"))
                                   at_most_box_fraction("coarse.dz", s.coarse.dz, s, 2, "");
                           }),
          integer("subgrid", c(&C::subgrid), integers(1, 1000),
                  "sub-bins per bin of the coarse-graining"),
          integer("samples_per_snapshot", c(&C::samples_per_snapshot), integers(1, 1000),
                  "coarse-grained samples per snapshot in the averaging phase: m - 1 more "
                  "samples at evenly spaced steps between two snapshots, each moved to the "
                  "wave's position at the snapshot (phase interpolated linearly) and averaged "
                  "into the snapshot's record; the trajectory is unchanged. See "
                  "docs/numerics.md \"Variance reduction\" for what it buys")
              .given_flag(c(&C::samples_per_snapshot_set))
              .default_from({}, "10, cut to the steps in one dem.snapshot_interval")
              .constrained("at most the steps in one dem.snapshot_interval"),
          words("observables", c(&C::observables),
                fixed({"phi", "velocity", "temperature_tensor", "stress", "rdf"}),
                "the coarse-grained fields to compute")
              .empty_allowed(),
          word("stress_weighting", c(&C::stress_weighting), fixed({"line", "point"}),
               "\"line\": the branch-line integral; \"point\": at the contact point (the "
               "paper's)")},
         {},
         ""});

    v.push_back(
        {"tfm",
         {word("model", t(&T::model), fixed({"ktgm", "isothermal"}),
               "kinetic theory with an energy equation, or a fixed temperature"),
          number("temperature", t(&T::temperature), open_closed(0, 1e6),
                 "T of the isothermal model"),
          word("g0", t(&T::g0), g0_names, "radial distribution at contact (closures/g0.hpp)"),
          number("phi_max", t(&T::phi_max), open(0, 1), "packing limit of g0")
              .constrained("> box.phi_avg",
                           [](const Scene& s) {
                               if (tfm_stages(s) && s.tfm.phi_max <= s.box.phi_avg)
                                   throw InputError(
                                       "tfm.phi_max", shortest(s.tfm.phi_max),
                                       "(box.phi_avg = " + shortest(s.box.phi_avg) + ", 1)");
                           }),
          flag("frictional", t(&T::frictional),
               "Johnson-Jackson frictional pressure Fr (phi - phi_min)^2 / (phi_max - phi)^5"),
          number("frictional_phi_min", t(&T::frictional_phi_min), closed(0, 1), "its onset phi_min")
              .constrained("< tfm.phi_max with frictional",
                           [](const Scene& s) {
                               const auto& tf = s.tfm;
                               if (tfm_stages(s) && tf.frictional &&
                                   !(tf.frictional_phi_min < tf.phi_max))
                                   throw InputError(
                                       "tfm.frictional_phi_min", shortest(tf.frictional_phi_min),
                                       "[0, tfm.phi_max = " + shortest(tf.phi_max) + ")");
                           }),
          number("frictional_fr", t(&T::frictional_fr), closed(0, 1e6), "its prefactor Fr"),
          flag("gas_production", t(&T::gas_production), "J_prod source of fluctuation energy"),
          flag("work_precision", t(&T::work_precision),
               "after a run that ends in a wave, the same scene on cells/2 and cells/4: error "
               "against run time per grid and a Richardson estimate of the wave's "
               "discretisation error (`/tfm/work_precision`, summary `tfm.work_precision`; "
               "about as much time again); and the tolerance study of "
               "`work_precision_integrators`"),
          integer("cells", t(&T::cells), integers(8, 1 << 20), "finite-volume cells"),
          word("integrator", t(&T::integrator), integrator_names, "the time integrator"),
          word("petsc_scheme", t(&T::petsc_scheme), petsc_schemes,
               "the PETSc TS scheme (integrator = \"petsc\")"),
          words("work_precision_integrators", t(&T::work_precision_integrators),
                tfm_integrator_labels,
                "with `work_precision`, on the scene's own grid: each integrator "
                "(tfm.integrator and petsc_scheme in one word) at rtol and atol x 10, 1, 1/10 "
                "of the scene's, its final wave against the scene's integrator at rtol/100 "
                "(`/tfm/work_precision_tolerance`, summary `tfm.work_precision.tolerance`). [] "
                "skips it. Cost: the reference alone takes 6-7x the run, the default (own "
                "integrator) about 10x the run in all (on cases/tfm/work-precision-044.toml: "
                "1.2 s run, 12 s study); each PETSc scheme adds 16-23x the IDA run there "
                "(docs/numerics.md). The default is the scene's own integrator because that is "
                "the error of the reported wave; list the others to compare integrators")
              .empty_allowed()
              .default_from(
                  [](Scene& s) {
                      s.tfm.work_precision_integrators = {tfm_integrator_label(s.tfm)};
                  },
                  "the scene's own, e.g. [\"ida\"]"),
          number("rtol", t(&T::rtol), open(0, 1), "relative tolerance of the integrator"),
          number("atol", t(&T::atol), open(0, 1), "absolute tolerance of the integrator"),
          number("t_end", t(&T::t_end), open_closed(0, 1e9), "simulated time"),
          number("output_interval", t(&T::output_interval), open_closed(0, 1e9),
                 "time between snapshots")
              .constrained("<= tfm.t_end",
                           [](const Scene& s) {
                               const auto& tf = s.tfm;
                               if (tfm_stages(s) && tf.output_interval > tf.t_end)
                                   throw InputError("tfm.output_interval",
                                                    shortest(tf.output_interval),
                                                    "(0, tfm.t_end = " + shortest(tf.t_end) + "]");
                           }),
          text("initial_profile", t(&T::initial_profile),
               "results.h5 whose DEM phi profile starts the run (\"\": the uniform state)"),
          number("perturbation", t(&T::perturbation), closed_open(0, 1),
                 "relative amplitude of the initial disturbance"),
          integer("seed", t(&T::seed), integers(0), "random seed of the initial disturbance")},
         {},
         "The two-fluid stages take phi_avg from `box.phi_avg`, the domain length from "
         "`box.size[2]`, St from `gas.stokes` and e from `particles.restitution`, so one scene "
         "describes both models."});

    v.push_back(
        {"stability",
         {number("k_min", at(&Scene::stability, &St::k_min), open_closed(0, 1e4),
                 "smallest wave number sampled"),
          number("k_max", at(&Scene::stability, &St::k_max), open_closed(0, 1e4),
                 "largest wave number sampled")
              .constrained("> k_min",
                           [](const Scene& s) {
                               const auto& tf = s.stability;
                               if (tf.k_max <= tf.k_min)
                                   throw InputError(
                                       "stability.k_max", shortest(tf.k_max),
                                       "(stability.k_min = " + shortest(tf.k_min) + ", inf)");
                           }),
          integer("points", at(&Scene::stability, &St::points), integers(2, 1000000),
                  "samples of the dispersion relation (k_c is found by root finding, not read "
                  "off the samples)")},
         {},
         ""});

    v.push_back({"continuation",
                 {number("lambda_min", at(&Scene::continuation, &Ct::lambda_min),
                         open_closed(0, 1e6), "shortest wavelength of the travelling-wave branch"),
                  number("lambda_max", at(&Scene::continuation, &Ct::lambda_max),
                         open_closed(0, 1e6), "longest wavelength")
                      .constrained("> lambda_min",
                                   [](const Scene& s) {
                                       const auto& ct = s.continuation;
                                       if (ct.lambda_max <= ct.lambda_min)
                                           throw InputError("continuation.lambda_max",
                                                            shortest(ct.lambda_max),
                                                            "(continuation.lambda_min = " +
                                                                shortest(ct.lambda_min) + ", inf)");
                                   }),
                  integer("max_points", at(&Scene::continuation, &Ct::max_points),
                          integers(1, 100000), "most points on the branch"),
                  number("step", at(&Scene::continuation, &Ct::step), open_closed(0, 1e6),
                         "initial arclength step")},
                 {},
                 ""});

    v.push_back(
        {"compare",
         {words("g0_models", at(&Scene::compare, &Cm::g0_models), g0_names,
                "the g0 models the DEM is compared with"),
          flag("fits", at(&Scene::compare, &Cm::fits), "fit phi_max and rate corrections"),
          flag("closed_loop", at(&Scene::compare, &Cm::closed_loop),
               "true: after the comparison, run the two-fluid (ktgm) model with plain KTGM, the "
               "fitted phi_max and the fitted rate corrections for each compare.g0_models "
               "entry, from a small disturbance and from the DEM profile, at the DEM's "
               "phi_avg, St, e and wavelength (compare/closed_loop.hpp; closed_loop_cells on one "
               "wavelength, t_end 300, IDA; about a second per run): /compare/closed_loop, "
               "summary compare.closed_loop"),
          integer("closed_loop_cells", at(&Scene::compare, &Cm::closed_loop_cells),
                  integers(16, 4096),
                  "cells of the closed loop's two-fluid runs on one wavelength (rerun with twice "
                  "as many to see its grid error)"),
          text("input", at(&Scene::compare, &Cm::input), "results.h5 to compare")
              .constrained("required when \"compare\" runs without \"dem\", empty with it",
                           [](const Scene& s) {
                               const bool compare = s.scene.has_stage("compare"),
                                          dem = s.scene.has_stage("dem");
                               const std::string& in = s.compare.input;
                               if (compare && !dem && in.empty())
                                   throw InputError("compare.input", "\"\"",
                                                    "a results.h5 path when stage \"compare\" runs "
                                                    "without stage \"dem\"");
                               // Otherwise the comparison would silently read the other file, not
                               // this run's DEM.
                               if (compare && dem && !in.empty())
                                   throw InputError(
                                       "compare.input", "\"" + in + "\"",
                                       "empty when stage \"dem\" runs too (the comparison "
                                       "then reads this run's DEM profiles); to compare "
                                       "another run, leave \"dem\" out of scene.stages");
                           })},
         {},
         ""});

    v.push_back({"report",
                 {words("formats", at(&Scene::report, &R::formats), fixed({"html", "md"}),
                        "report formats"),
                  flag("png", at(&Scene::report, &R::png), "write the figures as PNG")},
                 {},
                 ""});
    return v;
}

}  // namespace

Key number(std::string key, Access<double> m, Bounds b, std::string meaning) {
    return row(std::move(key), std::move(m), b, std::move(meaning));
}
Key integer(std::string key, Access<int> m, Bounds b, std::string meaning) {
    return row(std::move(key), std::move(m), b, std::move(meaning));
}
Key integer(std::string key, Access<unsigned long long> m, Bounds b, std::string meaning) {
    return row(std::move(key), std::move(m), b, std::move(meaning));
}
Key flag(std::string key, Access<bool> m, std::string meaning) {
    return row(std::move(key), std::move(m), {}, std::move(meaning));
}
Key word(std::string key, Access<std::string> m, Names allowed, std::string meaning) {
    Key k = row(std::move(key), std::move(m), {}, std::move(meaning));
    k.names = std::move(allowed);
    return k;
}
Key text(std::string key, Access<std::string> m, std::string meaning) {
    return row(std::move(key), std::move(m), {}, std::move(meaning));
}
Key words(std::string key, Access<std::vector<std::string>> m, Names allowed, std::string meaning) {
    Key k = row(std::move(key), std::move(m), {}, std::move(meaning));
    k.names = std::move(allowed);
    return k;
}
Key vector3(std::string key, Access<std::array<double, 3>> m, double lo, std::string meaning) {
    return row(std::move(key), std::move(m), at_least(lo), std::move(meaning));
}
Key computed(std::string key, Member m, std::string meaning) {
    return row(std::move(key), std::move(m), {}, std::move(meaning));
}

const std::vector<Section>& scene_schema() {
    static const std::vector<Section> s = make_schema();
    return s;
}

const Section& derived_schema() {
    using Dv = Derived;
    const auto dv = [](auto m) { return at(&Scene::derived, m); };
    static const Section s{
        "derived",
        {computed("mass", dv(&Dv::mass), "particle mass pi/6"),
         computed("m_eff", dv(&Dv::m_eff), "reduced mass m/2"),
         computed("inertia", dv(&Dv::inertia), "moment of inertia m/10"),
         computed("gamma_n", dv(&Dv::gamma_n),
                  "normal damping 2 sqrt(m* k_n)(-ln e)/sqrt(pi^2 + ln^2 e)"),
         computed("k_t", dv(&Dv::k_t), "tangential stiffness 2 k_n (1 - nu_P)/(2 - nu_P)"),
         computed("t_collision", dv(&Dv::t_collision), "true contact duration pi/omega_d"),
         computed("dt", dv(&Dv::dt), "time step dt_factor t_c"),
         computed("particles", dv(&Dv::particles), "N = round(phi_avg V/(pi/6))"),
         computed("phi_actual", dv(&Dv::phi_actual), "N (pi/6)/V"),
         computed("steps", dv(&Dv::steps),
                  "(t_spinup + t_average)/dt, with t_spinup_max when t_spinup = \"auto\""),
         computed("superficial_velocity_uniform", dv(&Dv::superficial_velocity_uniform),
                  "U_s of the uniform bed, (St/18)(1 - phi)^4.65"),
         computed("cohesion_cutoff", dv(&Dv::cohesion_cutoff),
                  "s_cut = 100 delta (0 without cohesion)")},
        {},
        "Computed by derive() and written to `OUT/scene.toml` after the keys; recomputed, never "
        "read, when the scene is run again."};
    return s;
}

}  // namespace schema

}  // namespace bedwave
