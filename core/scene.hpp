// The scene: one plain config struct per TOML section (SPEC section 6), filled with defaults,
// validated and completed with derived values by parse_scene() in scene.cpp. Everything is
// dimensionless (SPEC section 1): length d_p, time sqrt(d_p/g), density rho_s.
//
// To add a key: add the field here with its default and one row to its section's table in
// core/scene_schema.cpp (bounds, allowed names, meaning); the row drives the reader, its range
// checks, write_scene_toml() and docs/scenes.md (regenerate: `bedwave scene-docs`).
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace bedwave {

struct SceneSection {
    std::string name = "unnamed";
    // Subset of {"dem","tfm","stability","continuation","compare","report"}, in run order.
    std::vector<std::string> stages = {"dem"};
    bool has_stage(const std::string& s) const;
};

struct ParticlesConfig {
    double restitution = 0.9;      // e, (0, 1]
    double friction = 0.1;         // mu >= 0; 0 switches the tangential law off
    double poisson = 0.3;          // nu_P in [0, 0.5)
    double stiffness = 2e5;        // k_n / (rho_s g d_p^2) > 0
    double bond_number = 0.0;      // Bo >= 0; 0 switches cohesion off
    double min_separation = 8e-6;  // delta = delta*/d_p > 0
    bool clamp_normal = false;     // clamp F_n at 0 (e no longer exact)
};

struct GasConfig {
    bool enabled = true;
    double stokes = 55.0;                // St > 0
    double density_ratio = 1.4e-3;       // rho_g / rho_s, only for drag = "wen-yu"
    std::string drag = "wen-yu-stokes";  // "wen-yu-stokes" | "wen-yu"
};

struct BoxConfig {
    std::array<double, 3> size = {10.0, 10.0, 18.0};  // Lx, Ly, Lz
    double phi_avg = 0.44;                            // nominal; N is rounded from it
    double gravity = 1.0;                             // |g| >= 0, points to -z
    double shear_rate = 0.0;                          // Lees-Edwards du_x/dy
    double volume() const { return size[0] * size[1] * size[2]; }
};

struct DemConfig {
    double dt_factor = 0.02;       // dt = dt_factor * t_c, (0, 0.2]
    bool t_spinup_auto = false;    // t_spinup = "auto"
    double t_spinup = 100.0;       // fixed spin-up, or the upper bound when auto
    double t_spinup_max = 2000.0;  // auto spin-up gives up (and says so) after this time
    double t_average = 200.0;      // averaging window after the spin-up
    // t_average = "auto": average until the relative standard error of every headline wave
    // number (speed, amplitude, plateau) is at most target_error, checked every
    // t_average_check time units, from t_average_min up to t_average_max (a run that stops at
    // the maximum says so). t_average then holds t_average_max (the upper bound of the run).
    bool t_average_auto = false;
    double t_average_min = 50.0;
    double t_average_max = 2000.0;
    double t_average_check = 25.0;
    double snapshot_interval = 0.5;  // observers and time series every this many time units
    unsigned long long seed = 1;
    double initial_temperature = 0.1;
    double coupling_dz = 1.5;             // coupling grid spacing (rounded to fit Lz)
    std::string coupling_filter = "hat";  // "hat" | "gaussian"
    double coupling_width = 0.75;         // Gaussian standard deviation (grid spacing width/4)
    // The gas passes every this many steps (CFD-DEM's coupling interval); between them the
    // drag coefficients and u_s(z_p) are held and U_s is solved with the current velocities
    // (the total gas force stays N m g). 1: every step (the paper's; as before the key).
    int coupling_steps = 1;
    int threads = 0;                       // 0 = auto (all cores, at least 1000 particles each)
    std::string initial_state = "random";  // "random" | "plug" | "wave"
    int realizations = 1;                  // independent seeds averaged together
    // "auto": as many realizations side by side as the machine has cores, where threads do
    // not pay (pipeline/realizations_auto.cpp decides, logs and records the choice).
    bool realizations_auto = false;
    std::string backend = "native";           // "native" | "lammps"
    double checkpoint_interval = 100.0;       // time units between checkpoints (0 = only at exit)
    double particle_snapshot_interval = 0.0;  // particle dumps (HDF5 + XDMF); 0 = none
    // Relative standard error wanted on the headline wave numbers (speed, amplitude, plateau):
    // sets the projected run time in summary.json dem.convergence.
    double target_error = 0.01;
    // The averaging window of every realization cut into this many consecutive parts, each
    // with its wave numbers and their standard errors (summary dem.windows): whether the wave
    // still changes during the window, and towards what. 1 = none.
    int time_windows = 1;
};

struct CoarseConfig {
    double dz = 1.5;
    int subgrid = 10;
    // Coarse-grained samples per snapshot (variance reduction): the fields are also computed
    // at samples_per_snapshot - 1 evenly spaced steps between snapshots, moved to the wave
    // position at the snapshot (the phase interpolated linearly between snapshots) and
    // averaged into the snapshot's record. 1 = snapshots only. The default 10 is chosen by the
    // measurement in docs/numerics.md ("Variance reduction"); when not set it is cut to the
    // steps in one snapshot interval (derive()).
    int samples_per_snapshot = 10;
    bool samples_per_snapshot_set = false;  // given in the scene (then never cut, but checked)
    std::vector<std::string> observables = {"phi", "velocity", "temperature_tensor", "stress",
                                            "rdf"};
    std::string stress_weighting = "line";  // "line" (branch-line integral) | "point"
    bool wants(const std::string& o) const;
};

struct TfmConfig {
    std::string model = "ktgm";     // "ktgm" | "isothermal"
    double temperature = 1e-2;      // isothermal T
    std::string g0 = "lun-savage";  // registry name (closures/g0.hpp)
    double phi_max = 0.63;
    bool frictional = false;          // Johnson-Jackson frictional pressure
    double frictional_phi_min = 0.5;  // its onset: Fr (phi - phi_min)^2 / (phi_max - phi)^5
    double frictional_fr = 0.05;      // its prefactor Fr
    bool gas_production = true;       // J_prod source in the energy equation
    int cells = 256;
    // After a run that ends in a wave, the same scene on cells/2 and cells/4: error against
    // run time per grid and a Richardson estimate of the reported wave's discretisation error
    // (/tfm/work_precision, summary tfm.work_precision). Costs about as much again as the run
    // (ktgm-036: 11.4 s on 128 cells, 6.1 + 4.4 s on 64 and 32); false skips it and the
    // tolerance study below.
    bool work_precision = true;
    // With work_precision, also on the scene's own grid: each of these time integrators
    // (labels of tfm_integrator_labels()) at rtol and atol times 10, 1 and 1/10 against a
    // reference run of the scene's integrator at 1/100 (/tfm/work_precision_tolerance, summary
    // tfm.work_precision.tolerance). The parser's default is the scene's own integrator alone
    // (the reference dominates the cost: about 10x the run with it, each PETSc scheme 16-23x
    // the run more: docs/numerics.md); [] skips it.
    std::vector<std::string> work_precision_integrators = {"ida"};
    std::string integrator = "ida";    // "ida" | "petsc"
    std::string petsc_scheme = "bdf";  // "bdf" | "arkimex" (integrator = "petsc")
    double rtol = 1e-6;
    double atol = 1e-9;
    double t_end = 500.0;
    double output_interval = 5.0;
    std::string initial_profile;  // results.h5 whose DEM phi profile starts the run
    double perturbation = 1e-3;   // relative amplitude of the initial disturbance
    unsigned long long seed = 1;
};

// A time integrator and its scheme as one word: "ida", "petsc-bdf", "petsc-arkimex" (every
// allowed tfm.integrator with each of its schemes; the names in tfm.work_precision_integrators
// and in /tfm/work_precision_tolerance).
const std::vector<std::string>& tfm_integrator_labels();
std::string tfm_integrator_label(const TfmConfig& t);
// Sets t.integrator and t.petsc_scheme from a label; InputError (naming `key`) for another word.
void set_tfm_integrator(TfmConfig& t, const std::string& label,
                        const std::string& key = "tfm.work_precision_integrators");

struct StabilityConfig {
    double k_min = 0.01;
    double k_max = 3.0;
    int points = 200;
};

struct ContinuationConfig {
    double lambda_min = 4.5;
    double lambda_max = 60.0;
    int max_points = 30;
    double step = 0.5;
};

struct CompareConfig {
    std::vector<std::string> g0_models = {"carnahan-starling", "bagnold", "lun-savage", "ma-ahmadi",
                                          "torquato"};
    bool fits = true;
    bool closed_loop = false;
    int closed_loop_cells = 96;  // the closed loop's grid on one wavelength (its grid check)
    std::string input;           // results.h5 to compare when the scene has no "dem" stage
};

struct ReportConfig {
    std::vector<std::string> formats = {"html", "md"};
    bool png = true;
};

// Values computed from the sections above, once, in parse_scene(). Written to OUT/scene.toml.
struct Derived {
    double mass = 0.0;         // pi/6
    double m_eff = 0.0;        // reduced mass m/2
    double inertia = 0.0;      // m/10
    double gamma_n = 0.0;      // normal damping
    double k_t = 0.0;          // tangential stiffness
    double t_collision = 0.0;  // true contact duration pi/omega_d
    double dt = 0.0;
    long long particles = 0;  // N = round(phi_avg V / (pi/6))
    double phi_actual = 0.0;  // N (pi/6) / V
    double t_run = 0.0;       // t_spinup + t_average, at most (t_spinup_max when auto)
    long long steps = 0;      // t_run / dt, rounded up
    double superficial_velocity_uniform = 0.0;  // (St/18)(1-phi)^4.65
    double cohesion_cutoff = 0.0;               // s_cut = 100 delta (0 without cohesion)
};

struct Scene {
    SceneSection scene;
    ParticlesConfig particles;
    GasConfig gas;
    BoxConfig box;
    DemConfig dem;
    CoarseConfig coarse;
    TfmConfig tfm;
    StabilityConfig stability;
    ContinuationConfig continuation;
    CompareConfig compare;
    ReportConfig report;
    Derived derived;
    std::string source_path;  // where it was read from ("" for a string)
};

// One "section.key=value" override from --set; value is parsed as TOML (so 0.5, true,
// "hat" and [1,2,3] all work; a bare word is taken as a string).
struct Override {
    std::string key;
    std::string value;
};

// Parse, apply overrides, validate and derive. Throws InputError naming the key, the value and
// the allowed range. A [sweep] section is not allowed here: use expand_sweep().
Scene parse_scene_file(const std::string& path, const std::vector<Override>& overrides = {});
Scene parse_scene_string(const std::string& toml, const std::vector<Override>& overrides = {},
                         const std::string& source_name = "<string>");

// A [sweep] section maps keys to lists of values; the points are the Cartesian product, in
// table order (last key fastest), or with mode = "zip" the i-th values of all lists together. Each
// point becomes a full Scene with a name suffix and the overrides it applied. Without [sweep], one
// point with no overrides.
struct SweepPoint {
    std::string label;  // e.g. "box.phi_avg=0.36,gas.stokes=28"
    std::vector<Override> overrides;
    Scene scene;
};
std::vector<SweepPoint> expand_sweep_file(const std::string& path,
                                          const std::vector<Override>& overrides = {});
std::vector<SweepPoint> expand_sweep_string(const std::string& toml,
                                            const std::vector<Override>& overrides = {},
                                            const std::string& source_name = "<string>");

// Recompute Derived from the sections (and validate cross-section consistency).
void derive(Scene& s);

// coarse.samples_per_snapshot as a run uses it, with snapshot_steps steps in one snapshot
// interval: the default (not set) is cut to snapshot_steps; a value set above it is bad input
// (InputError naming the key and the range). The one rule, for derive() and dem::run_dem.
int samples_per_snapshot(int requested, bool set, long long snapshot_steps);

// The effective scene (all keys, defaults filled) as TOML, with a [derived] table and the
// build's version in a comment and in scene.version.
std::string write_scene_toml(const Scene& s);

Override parse_override(const std::string& text);  // "a.b=v" -> {a.b, v}; InputError if bad

}  // namespace bedwave
