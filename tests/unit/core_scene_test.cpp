// Scene parser: defaults, derived values, overrides, sweeps, the effective-scene round trip,
// and one test per kind of bad input, each checking that the message names the key (and the
// value / the allowed range where there is one).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/errors.hpp"
#include "core/scene.hpp"

using namespace bedwave;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Expects parse to fail with an InputError whose message contains every fragment.
void expect_error(const std::string& toml, const std::vector<std::string>& fragments,
                  const std::vector<Override>& ov = {}) {
    try {
        parse_scene_string(toml, ov);
        FAIL() << "no error for:\n" << toml;
    } catch (const InputError& e) {
        const std::string msg = e.what();
        for (const auto& f : fragments) {
            EXPECT_NE(msg.find(f), std::string::npos)
                << "message '" << msg << "' lacks '" << f << "'";
        }
    }
}

}  // namespace

TEST(Scene, DefaultsAreTheSpecValues) {
    const Scene s = parse_scene_string("");
    EXPECT_EQ(s.scene.stages, std::vector<std::string>{"dem"});
    EXPECT_DOUBLE_EQ(s.particles.restitution, 0.9);
    EXPECT_DOUBLE_EQ(s.particles.friction, 0.1);
    EXPECT_DOUBLE_EQ(s.particles.poisson, 0.3);
    EXPECT_DOUBLE_EQ(s.particles.stiffness, 2e5);
    EXPECT_DOUBLE_EQ(s.particles.bond_number, 0.0);
    EXPECT_DOUBLE_EQ(s.particles.min_separation, 8e-6);
    EXPECT_FALSE(s.particles.clamp_normal);
    EXPECT_TRUE(s.gas.enabled);
    EXPECT_DOUBLE_EQ(s.gas.stokes, 55.0);
    EXPECT_DOUBLE_EQ(s.gas.density_ratio, 1.4e-3);
    EXPECT_EQ(s.gas.drag, "wen-yu-stokes");
    EXPECT_EQ(s.box.size, (std::array<double, 3>{10, 10, 18}));
    EXPECT_DOUBLE_EQ(s.box.phi_avg, 0.44);
    EXPECT_DOUBLE_EQ(s.box.gravity, 1.0);
    EXPECT_DOUBLE_EQ(s.box.shear_rate, 0.0);
    EXPECT_DOUBLE_EQ(s.dem.dt_factor, 0.02);
    EXPECT_DOUBLE_EQ(s.dem.coupling_dz, 1.5);
    EXPECT_EQ(s.dem.coupling_filter, "hat");
    EXPECT_EQ(s.dem.initial_state, "random");
    EXPECT_EQ(s.dem.backend, "native");
    EXPECT_EQ(s.dem.realizations, 1);
    EXPECT_FALSE(s.dem.t_spinup_auto);
    EXPECT_DOUBLE_EQ(s.coarse.dz, 1.5);
    EXPECT_EQ(s.coarse.subgrid, 10);
    EXPECT_EQ(s.coarse.observables.size(), 5u);
    EXPECT_EQ(s.coarse.stress_weighting, "line");
    EXPECT_EQ(s.tfm.model, "ktgm");
    EXPECT_DOUBLE_EQ(s.tfm.phi_max, 0.63);
    EXPECT_EQ(s.tfm.integrator, "ida");
    EXPECT_TRUE(s.tfm.gas_production);
}

TEST(Scene, DerivedValuesFollowSpec21) {
    const Scene s = parse_scene_string("[particles]\nrestitution = 0.9\nstiffness = 2e5\n");
    const auto& d = s.derived;
    const double m = kPi / 6, ms = m / 2;
    EXPECT_DOUBLE_EQ(d.mass, m);
    EXPECT_DOUBLE_EQ(d.m_eff, ms);
    EXPECT_DOUBLE_EQ(d.inertia, m / 10);
    const double lne = std::log(0.9);
    const double gamma = 2 * std::sqrt(ms * 2e5) * (-lne) / std::sqrt(kPi * kPi + lne * lne);
    EXPECT_NEAR(d.gamma_n, gamma, 1e-12 * gamma);
    EXPECT_NEAR(d.k_t, 2 * 2e5 * 0.7 / 1.7, 1e-9);
    // t_c = pi / sqrt((k/m*) / (1 + 1/alpha^2)), alpha = pi / ln e (SPEC 2.1, corrected form).
    const double alpha = kPi / lne;
    const double tc = kPi / std::sqrt((2e5 / ms) / (1 + 1 / (alpha * alpha)));
    EXPECT_NEAR(d.t_collision, tc, 1e-12 * tc);
    EXPECT_NEAR(d.dt, 0.02 * tc, 1e-15);
    EXPECT_EQ(d.particles, std::llround(0.44 * 1800 / m));  // 1513
    EXPECT_EQ(d.particles, 1513);
    EXPECT_NEAR(d.phi_actual, 1513 * m / 1800, 1e-15);
    EXPECT_NEAR(d.superficial_velocity_uniform, 55.0 / 18 * std::pow(1 - d.phi_actual, 4.65),
                1e-12);
    EXPECT_EQ(d.steps, static_cast<long long>(std::ceil((100.0 + 200.0) / d.dt - 1e-9)));
    EXPECT_DOUBLE_EQ(d.cohesion_cutoff, 0.0);
}

TEST(Scene, ElasticParticlesHaveNoDamping) {
    const Scene s = parse_scene_string("[particles]\nrestitution = 1.0\n");
    EXPECT_EQ(s.derived.gamma_n, 0.0);
    EXPECT_NEAR(s.derived.t_collision, kPi / std::sqrt(2e5 / (kPi / 12)), 1e-15);
}

TEST(Scene, CohesionCutoffAndAutoSpinup) {
    const Scene s = parse_scene_string(
        "[particles]\nbond_number = 2\nmin_separation = 1e-5\n[dem]\nt_spinup = \"auto\"\n"
        "t_spinup_max = 1000\nt_average = 100\n");
    EXPECT_NEAR(s.derived.cohesion_cutoff, 1e-3, 1e-15);
    EXPECT_TRUE(s.dem.t_spinup_auto);
    EXPECT_EQ(s.derived.steps, static_cast<long long>(std::ceil(1100.0 / s.derived.dt - 1e-9)));
}

TEST(Scene, StagesAreRunInCanonicalOrder) {
    const Scene s = parse_scene_string("[scene]\nstages = [\"stability\", \"dem\", \"tfm\"]\n");
    EXPECT_EQ(s.scene.stages, (std::vector<std::string>{"dem", "tfm", "stability"}));
}

TEST(Scene, OverridesReplaceKeysAndParseTomlValues) {
    const Scene s =
        parse_scene_string("[box]\nphi_avg = 0.3\n", {{"box.phi_avg", "0.5"},
                                                      {"dem.coupling_filter", "gaussian"},
                                                      {"box.size", "[10, 10, 6]"},
                                                      {"gas.enabled", "false"},
                                                      {"dem.t_spinup", "auto"}});
    EXPECT_DOUBLE_EQ(s.box.phi_avg, 0.5);
    EXPECT_EQ(s.dem.coupling_filter, "gaussian");  // bare word taken as a string
    EXPECT_DOUBLE_EQ(s.box.size[2], 6.0);
    EXPECT_FALSE(s.gas.enabled);
    EXPECT_TRUE(s.dem.t_spinup_auto);
}

TEST(Scene, OverrideSyntaxErrors) {
    EXPECT_THROW(parse_override("nodot=1"), InputError);
    EXPECT_THROW(parse_override("box.phi_avg"), InputError);
    EXPECT_THROW(parse_override("box.phi_avg="), InputError);
    const Override o = parse_override("box.phi_avg=0.4");
    EXPECT_EQ(o.key, "box.phi_avg");
    EXPECT_EQ(o.value, "0.4");
    expect_error("", {"--set nosuch.key", "section"}, {{"nosuch.key", "1"}});
    expect_error("", {"box.phi_avg", "0.7"}, {{"box.phi_avg", "0.7"}});
}

TEST(Scene, EffectiveSceneRoundTrips) {
    const Scene a = parse_scene_string(
        "[scene]\nname = \"rt\"\nstages = [\"dem\", \"tfm\"]\n[particles]\nfriction = 0.25\n"
        "[box]\nsize = [8, 9, 12]\nphi_avg = 0.5\n[dem]\nt_spinup = \"auto\"\nseed = 7\n"
        "[coarse]\nobservables = [\"phi\", \"stress\"]\n[tfm]\nmodel = \"isothermal\"\n");
    const std::string text = write_scene_toml(a);
    const Scene b = parse_scene_string(text);
    EXPECT_EQ(write_scene_toml(b), text);
    EXPECT_EQ(b.scene.name, "rt");
    EXPECT_DOUBLE_EQ(b.particles.friction, 0.25);
    EXPECT_EQ(b.dem.seed, 7u);
    EXPECT_TRUE(b.dem.t_spinup_auto);
    EXPECT_EQ(b.coarse.observables, (std::vector<std::string>{"phi", "stress"}));
    EXPECT_EQ(b.derived.particles, a.derived.particles);
    EXPECT_NE(text.find("[derived]"), std::string::npos);
    EXPECT_NE(text.find("particles = "), std::string::npos);
}

// tfm.work_precision_integrators: labels "ida" and "petsc-<scheme>", by default the scene's
// own integrator alone, the empty list allowed (no tolerance study), written back as given; a
// label maps onto tfm.integrator and tfm.petsc_scheme and back.
TEST(Scene, WorkPrecisionIntegratorsAreLabelsOfIntegratorAndScheme) {
    const std::vector<std::string> all = {"ida", "petsc-bdf", "petsc-arkimex"};
    EXPECT_EQ(tfm_integrator_labels(), all);
    EXPECT_EQ(parse_scene_string("").tfm.work_precision_integrators,
              std::vector<std::string>{"ida"});
    EXPECT_EQ(parse_scene_string("[tfm]\nintegrator = \"petsc\"\npetsc_scheme = \"arkimex\"\n")
                  .tfm.work_precision_integrators,
              std::vector<std::string>{"petsc-arkimex"});
    const Scene a =
        parse_scene_string("[tfm]\nwork_precision_integrators = [\"petsc-arkimex\", \"ida\"]\n");
    EXPECT_EQ(a.tfm.work_precision_integrators, (std::vector<std::string>{"petsc-arkimex", "ida"}));
    const Scene b = parse_scene_string(write_scene_toml(a));
    EXPECT_EQ(b.tfm.work_precision_integrators, a.tfm.work_precision_integrators);
    EXPECT_TRUE(parse_scene_string("", {{"tfm.work_precision_integrators", "[]"}})
                    .tfm.work_precision_integrators.empty());
    TfmConfig t;
    EXPECT_EQ(tfm_integrator_label(t), "ida");
    set_tfm_integrator(t, "petsc-arkimex");
    EXPECT_EQ(t.integrator, "petsc");
    EXPECT_EQ(t.petsc_scheme, "arkimex");
    EXPECT_EQ(tfm_integrator_label(t), "petsc-arkimex");
    set_tfm_integrator(t, "ida");
    EXPECT_EQ(t.integrator, "ida");
    EXPECT_EQ(tfm_integrator_label(t), "ida");
    // "petsc" alone names no scheme: not a label.
    EXPECT_THROW(set_tfm_integrator(t, "petsc"), InputError);
}

TEST(SceneErrors, UnknownWorkPrecisionIntegrator) {
    expect_error("[tfm]\nwork_precision_integrators = [\"ida\", \"rk4\"]\n",
                 {"tfm.work_precision_integrators", "rk4", "petsc-arkimex"});
    expect_error("[tfm]\nwork_precision_integrators = [\"petsc\"]\n",
                 {"tfm.work_precision_integrators", "\"petsc\"", "petsc-bdf"});
    expect_error("[tfm]\nwork_precision_integrators = [\"ida\", \"ida\"]\n",
                 {"tfm.work_precision_integrators", "repeats"});
    expect_error("[tfm]\nwork_precision_integrators = \"ida\"\n",
                 {"tfm.work_precision_integrators", "a list of"});
}

TEST(Scene, SweepIsTheCartesianProduct) {
    const auto pts = expand_sweep_string(
        "[scene]\nname = \"vfs\"\n[sweep]\n\"box.phi_avg\" = [0.36, 0.44, 0.52]\n"
        "gas.stokes = [55, 28]\n");
    ASSERT_EQ(pts.size(), 6u);
    // Keys in table order (box.phi_avg before gas.stokes), last axis fastest.
    EXPECT_DOUBLE_EQ(pts[0].scene.box.phi_avg, 0.36);
    EXPECT_DOUBLE_EQ(pts[0].scene.gas.stokes, 55);
    EXPECT_DOUBLE_EQ(pts[1].scene.gas.stokes, 28);
    EXPECT_DOUBLE_EQ(pts[5].scene.box.phi_avg, 0.52);
    EXPECT_EQ(pts[1].label, "box.phi_avg=0.36,gas.stokes=28");
    EXPECT_EQ(pts[1].scene.scene.name, "vfs[box.phi_avg=0.36,gas.stokes=28]");
    const auto one = expand_sweep_string("[box]\nphi_avg = 0.3\n");
    ASSERT_EQ(one.size(), 1u);
    EXPECT_TRUE(one[0].label.empty());
}

TEST(Scene, ZipSweepPairsTheLists) {
    const auto pts = expand_sweep_string(
        "[sweep]\nmode = \"zip\"\n\"particles.restitution\" = [0.9, 1.0]\n"
        "\"particles.friction\" = [0.1, 0.0]\n");
    ASSERT_EQ(pts.size(), 2u);
    EXPECT_DOUBLE_EQ(pts[0].scene.particles.friction, 0.1);
    EXPECT_DOUBLE_EQ(pts[1].scene.particles.restitution, 1.0);
    EXPECT_DOUBLE_EQ(pts[1].scene.particles.friction, 0.0);
    EXPECT_THROW(expand_sweep_string("[sweep]\nmode = \"zip\"\n\"box.phi_avg\" = [0.3, 0.4]\n"
                                     "\"gas.stokes\" = [55.0]\n"),
                 InputError);
    EXPECT_THROW(expand_sweep_string("[sweep]\nmode = \"diagonal\"\n\"box.phi_avg\" = [0.3]\n"),
                 InputError);
}

TEST(Scene, SweepErrorsNameThePoint) {
    try {
        expand_sweep_string("[sweep]\n\"box.phi_avg\" = [0.4, 0.9]\n");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("box.phi_avg=0.9"), std::string::npos) << e.what();
    }
    expect_error("[sweep]\n\"box.phi_avg\" = [0.4]\n", {"sweep", "expand_sweep"});
    EXPECT_THROW(expand_sweep_string("[sweep]\n\"box.phi_avg\" = []\n"), InputError);
    EXPECT_THROW(expand_sweep_string("[sweep]\n\"box.phi_avg\" = 0.4\n"), InputError);
}

// A --set of a swept key would be overwritten by every point: refused, naming the key, the
// value and the sweep's list; a --set of any other key applies to every point.
TEST(Scene, ASetOfASweptKeyIsRefusedByName) {
    const std::string toml = "[sweep]\n\"dem.seed\" = [1, 2]\n";
    try {
        (void)expand_sweep_string(toml, {{"dem.seed", "9"}});
        FAIL() << "a --set of the swept dem.seed was taken";
    } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("--set dem.seed"), std::string::npos) << what;
        EXPECT_NE(what.find("9"), std::string::npos) << what;
        EXPECT_NE(what.find("[1, 2]"), std::string::npos) << what;
    }
    const auto pts = expand_sweep_string(toml, {{"box.phi_avg", "0.4"}});
    ASSERT_EQ(pts.size(), 2u);
    EXPECT_DOUBLE_EQ(pts[1].scene.box.phi_avg, 0.4);
    EXPECT_EQ(pts[1].scene.dem.seed, 2u);
}

TEST(Scene, FileRoundTripAndMissingFile) {
    const std::string path = ::testing::TempDir() + "/scene_test.toml";
    {
        std::ofstream o(path);
        o << "[box]\nphi_avg = 0.3\n";
    }
    EXPECT_DOUBLE_EQ(parse_scene_file(path).box.phi_avg, 0.3);
    try {
        parse_scene_file("/nonexistent/dir/scene.toml");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/scene.toml"), std::string::npos);
    }
}

// ---- bad input: each kind with its message ---------------------------------------------
TEST(SceneErrors, UnknownKey) {
    expect_error("[particles]\nstifness = 1e5\n",
                 {"particles.stifness", "known keys", "stiffness"});
}
TEST(SceneErrors, UnknownSection) {
    expect_error("[partikles]\n", {"partikles", "section"});
}
TEST(SceneErrors, WrongType) {
    expect_error("[particles]\nstiffness = \"big\"\n", {"particles.stiffness", "big", "number"});
}
TEST(SceneErrors, NegativeStiffness) {
    expect_error("[particles]\nstiffness = -5.0\n", {"particles.stiffness", "-5", "(0"});
}
TEST(SceneErrors, PhiAvgTooDense) {
    expect_error("[box]\nphi_avg = 0.64\n", {"box.phi_avg", "0.64", "(0, 0.64)"});
}
TEST(SceneErrors, RestitutionAboveOne) {
    expect_error("[particles]\nrestitution = 1.2\n", {"particles.restitution", "1.2", "(0, 1]"});
}
TEST(SceneErrors, RestitutionZero) {
    expect_error("[particles]\nrestitution = 0\n", {"particles.restitution", "(0, 1]"});
}
TEST(SceneErrors, NegativeFriction) {
    expect_error("[particles]\nfriction = -0.1\n", {"particles.friction", "-0.1", "[0"});
}
TEST(SceneErrors, DtFactorAboveLimit) {
    expect_error("[dem]\ndt_factor = 0.25\n", {"dem.dt_factor", "0.25", "0.2]"});
}
TEST(SceneErrors, BoxSmallerThanAParticle) {
    expect_error("[box]\nsize = [10, 0.5, 18]\n", {"box.size", "0.5", ">= 2"});
}
TEST(SceneErrors, BoxWrongShape) {
    expect_error("[box]\nsize = [10, 10]\n", {"box.size", "3 numbers"});
}
TEST(SceneErrors, EmptyStages) {
    expect_error("[scene]\nstages = []\n", {"scene.stages", "non-empty"});
}
TEST(SceneErrors, UnknownStage) {
    expect_error("[scene]\nstages = [\"dem\", \"plot\"]\n", {"scene.stages", "plot", "\"tfm\""});
}
TEST(SceneErrors, RepeatedStage) {
    expect_error("[scene]\nstages = [\"dem\", \"dem\"]\n", {"scene.stages", "repeats"});
}
TEST(SceneErrors, MalformedTomlHasLineNumber) {
    expect_error("[box]\nphi_avg = 0.4\nsize = [1, 2\n", {"<string>:3", "TOML syntax error"});
}
TEST(SceneErrors, UnknownG0Model) {
    expect_error("[tfm]\ng0 = \"magic\"\n", {"tfm.g0", "magic", "carnahan-starling"});
}
TEST(SceneErrors, UnknownFilter) {
    expect_error("[dem]\ncoupling_filter = \"box\"\n", {"dem.coupling_filter", "box", "gaussian"});
}
TEST(SceneErrors, UnknownInitialState) {
    expect_error("[dem]\ninitial_state = \"lattice\"\n", {"dem.initial_state", "lattice", "plug"});
}
TEST(SceneErrors, StokesMustBePositive) {
    expect_error("[gas]\nstokes = 0\n", {"gas.stokes", "(0"});
}
TEST(SceneErrors, SubgridNotInteger) {
    expect_error("[coarse]\nsubgrid = 2.5\n", {"coarse.subgrid", "integer"});
}
TEST(SceneErrors, SamplesPerSnapshotOutOfRange) {
    expect_error("[coarse]\nsamples_per_snapshot = 0\n",
                 {"coarse.samples_per_snapshot", "0", "[1"});
    // More samples than steps in one snapshot interval (0.001 = 14 steps at dt_factor 0.02).
    expect_error(
        "[scene]\nstages = [\"dem\"]\n[dem]\nsnapshot_interval = 0.001\n"
        "[coarse]\nsamples_per_snapshot = 20\n",
        {"coarse.samples_per_snapshot", "20", "steps in one dem.snapshot_interval"});
}
TEST(Scene, SamplesPerSnapshotDefaultIsCutToTheStepsOfAnInterval) {
    const Scene a = parse_scene_string("[scene]\nstages = [\"dem\"]\n");
    EXPECT_EQ(a.coarse.samples_per_snapshot, 10);
    EXPECT_FALSE(a.coarse.samples_per_snapshot_set);
    const Scene b =
        parse_scene_string("[scene]\nstages = [\"dem\"]\n[dem]\nsnapshot_interval = 0.0003\n");
    const long long steps = std::llround(0.0003 / b.derived.dt);
    ASSERT_LT(steps, 10);
    EXPECT_EQ(b.coarse.samples_per_snapshot, static_cast<int>(std::max(1LL, steps)));
    const Scene c = parse_scene_string("[coarse]\nsamples_per_snapshot = 3\n");
    EXPECT_EQ(c.coarse.samples_per_snapshot, 3);
    EXPECT_TRUE(c.coarse.samples_per_snapshot_set);
}
TEST(SceneErrors, UnknownObservable) {
    expect_error("[coarse]\nobservables = [\"phi\", \"vorticity\"]\n",
                 {"coarse.observables", "vorticity", "rdf"});
}
TEST(SceneErrors, SpinupWord) {
    expect_error("[dem]\nt_spinup = \"soon\"\n", {"dem.t_spinup", "soon", "auto"});
}
TEST(SceneErrors, NegativeThreads) {
    expect_error("[dem]\nthreads = -1\n", {"dem.threads", "-1"});
}
TEST(SceneErrors, CouplingGridTooCoarse) {
    expect_error("[box]\nsize = [10, 10, 6]\n[dem]\ncoupling_dz = 2.5\n",
                 {"dem.coupling_dz", "2.5", "3 coupling cells"});
}
TEST(SceneErrors, PlugNeedsRoomBelowPlugDensity) {
    expect_error("[box]\nphi_avg = 0.61\n[dem]\ninitial_state = \"plug\"\n",
                 {"box.phi_avg", "0.61", "plug"});
}
TEST(SceneErrors, PhiMaxBelowPhiAvg) {
    expect_error("[scene]\nstages = [\"tfm\"]\n[box]\nphi_avg = 0.6\n[tfm]\nphi_max = 0.55\n",
                 {"tfm.phi_max", "0.55", "box.phi_avg"});
}
TEST(SceneErrors, KRangeReversed) {
    expect_error("[stability]\nk_min = 2\nk_max = 1\n", {"stability.k_max", "k_min"});
}
TEST(SceneErrors, CompareWithoutData) {
    expect_error("[scene]\nstages = [\"compare\"]\n", {"compare.input", "results.h5"});
}
TEST(SceneErrors, CompareInputBesideTheDemStage) {
    // A rerun of a re-analysed point (its scene.toml holds compare.input) with the dem stage
    // added back would compare the old data: refused, naming the key.
    expect_error(
        "[scene]\nstages = [\"dem\", \"compare\"]\n[compare]\ninput = \"old/results.h5\"\n",
        {"compare.input", "old/results.h5", "dem"});
}
TEST(SceneErrors, SnapshotIntervalLongerThanWindow) {
    expect_error("[dem]\nt_average = 10\nsnapshot_interval = 20\n",
                 {"dem.snapshot_interval", "20", "t_average"});
}
TEST(SceneErrors, LammpsBackendParsesUnknownBackendRefused) {
    // "lammps" is a valid name; what that backend cannot run is refused when the run starts
    // (dem_lammps/lammps_scene_check.cpp, tests/unit/app_lammps_backend_test.cpp).
    EXPECT_EQ(parse_scene_string("[dem]\nbackend = \"lammps\"\n").dem.backend, "lammps");
    expect_error("[dem]\nbackend = \"gromacs\"\n", {"dem.backend", "gromacs"});
}
TEST(SceneErrors, SectionIsNotATable) {
    expect_error("box = 3\n", {"box", "table"});
}
TEST(SceneErrors, BadBoolean) {
    expect_error("[gas]\nenabled = \"yes\"\n", {"gas.enabled", "yes", "true or false"});
}
TEST(SceneErrors, NaNRejected) {
    expect_error("[box]\ngravity = nan\n", {"box.gravity", "nan"});
}

// Found by the fuzzer: an integer too large for an exact double escaped as bad_optional_access.
TEST(SceneErrors, HugeIntegerIsARangeError) {
    expect_error("[particles]\nrestitution = 888888888888888888\n", {"particles.restitution"});
    expect_error("", {"particles.restitution"}, {{"particles.restitution", "888888888888888888"}});
}

// Found by the fuzzer: a control character in a string made the effective scene unreadable.
TEST(Scene, ControlCharactersSurviveTheEffectiveScene) {
    const Scene a = parse_scene_string("[scene]\nname = \"a\\rb\\u0001c\"\n");
    const Scene b = parse_scene_string(write_scene_toml(a));
    EXPECT_EQ(b.scene.name,
              "a\rb\x01"
              "c");
}

// The frictional pressure's onset must lie below tfm.phi_max (else the law has no range), and
// both new keys round-trip through the effective scene.
TEST(SceneErrors, FrictionalOnsetAbovePhiMax) {
    expect_error(
        "[scene]\nstages = [\"stability\"]\n[tfm]\nfrictional = true\n"
        "frictional_phi_min = 0.63\n",
        {"tfm.frictional_phi_min", "0.63", "tfm.phi_max"});
    expect_error("[tfm]\nfrictional_fr = -1.0\n", {"tfm.frictional_fr", "-1"});
    const Scene s = parse_scene_string("[tfm]\nfrictional_phi_min = 0.6\nfrictional_fr = 1e-6\n");
    const Scene r = parse_scene_string(write_scene_toml(s));
    EXPECT_DOUBLE_EQ(r.tfm.frictional_phi_min, 0.6);
    EXPECT_DOUBLE_EQ(r.tfm.frictional_fr, 1e-6);
}
