#include "app/cli.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/report_cmd.hpp"
#include "app/status_cmd.hpp"
#include "closures/registry.hpp"
#include "core/errors.hpp"
#include "core/format.hpp"
#include "core/json.hpp"
#include "core/progress.hpp"
#include "core/scene_schema.hpp"
#include "core/units.hpp"
#include "core/version.hpp"
#include "pipeline/stages.hpp"

namespace bedwave::app {

namespace {

int closures_command(double phi, double T, double e, const std::string& g0_name, double phi_max,
                     double stokes, bool as_json) {
    closures::KtgmParams p;
    p.restitution = e;
    const closures::G0Model* model = nullptr;
    try {
        model = &closures::g0_model(g0_name);
    } catch (const closures::DomainError&) {
        throw InputError("--g0", '"' + g0_name + '"', "one of " + closures::g0_names());
    }
    p.g0 = model->kind;
    p.phi_max = phi_max > 0 ? phi_max : model->phi_max_default;
    if (!(e >= 0.0 && e <= 1.0)) throw InputError("--restitution", shortest(e), "[0, 1]");
    if (!(phi >= 0.0 && phi < 1.0)) throw InputError("--phi", shortest(phi), "[0, 1)");
    if (!(T >= 0.0)) throw InputError("--temperature", shortest(T), "[0, inf)");
    if (!(p.phi_max > 0.0 && p.phi_max < 1.0)) {
        throw InputError("--phi-max", shortest(p.phi_max), "(0, 1)");
    }
    std::optional<double> st;
    if (stokes >= 0.0) {
        if (!(stokes > 0.0)) throw InputError("--stokes", shortest(stokes), "(0, inf)");
        st = stokes;
    }
    closures::ClosureValues v;
    try {
        v = closures::evaluate_all(phi, T, p, st);
    } catch (const closures::DomainError& ex) {
        throw InputError("--phi", shortest(phi),
                         std::string("[0, phi_max) for g0 model '") + g0_name + "': " + ex.what());
    }
    json::Value out = json::Value::object();
    out["phi"] = phi;
    out["temperature"] = T;
    out["restitution"] = e;
    out["g0_model"] = g0_name;
    out["phi_max"] = p.phi_max;
    out["g0"] = v.g0;
    out["pressure"] = v.pressure;
    out["shear_viscosity"] = v.shear_viscosity;
    out["bulk_viscosity"] = v.bulk_viscosity;
    out["conductivity"] = v.conductivity;
    out["dissipation"] = v.dissipation;
    if (v.drag_beta) {
        out["stokes"] = *st;
        out["drag_beta"] = *v.drag_beta;
    }
    if (as_json) {
        std::cout << json::dump(out) << "\n";
    } else {
        for (const auto& [k, val] : out.items()) {
            std::cout << k << " = "
                      << (val.is_string()         ? val.get<std::string>()
                          : val.is_number_float() ? shortest(val.get<double>())
                                                  : json::dump(val, 0))
                      << "\n";
        }
    }
    return 0;
}

// Dimensional inputs -> the scene's dimensionless groups (or back with --to-dimensional).
int units_command(const units::Dimensional& d, const units::Dimensionless& q, bool back, double e) {
    json::Value out = json::Value::object();
    if (!back) {
        const auto r = units::to_dimensionless(d);
        out["particles.stiffness"] = r.stiffness;
        out["gas.stokes"] = r.stokes;
        // Cohesion groups only when the cohesion inputs were given (--hamaker, --delta-star).
        if (d.hamaker > 0.0) out["particles.bond_number"] = r.bond_number;
        if (d.delta_star > 0.0) out["particles.min_separation"] = r.min_separation;
        out["t_collision_s"] = units::collision_time_seconds(d, e);
    } else {
        const auto r = units::to_dimensional(q, d.d_p, d.rho_s, d.g);
        out["d_p"] = r.d_p;
        out["rho_s"] = r.rho_s;
        out["mu_g"] = r.mu_g;
        out["k_n"] = r.k_n;
        out["hamaker"] = r.hamaker;
        out["delta_star"] = r.delta_star;
        out["g"] = r.g;
    }
    const auto sc = units::scales(d.d_p, d.rho_s, d.g);
    out["scales"]["length_m"] = sc.length;
    out["scales"]["time_s"] = sc.time;
    out["scales"]["velocity_m_per_s"] = sc.velocity;
    out["scales"]["stress_Pa"] = sc.stress;
    std::cout << json::dump(out) << "\n";
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"bedwave: DEM and two-fluid models of the 1D travelling wave in a fluidized bed"};
    app.set_version_flag("--version", std::string("bedwave ") + version());
    app.require_subcommand(1);
    bool quiet = false;
    app.add_flag("--quiet,-q", quiet, "no progress on stderr");

    auto* run = app.add_subcommand("run", "run a scene (all its stages, or every sweep point)");
    std::string scene_path, out_dir;
    std::vector<std::string> sets;
    bool resume = false;
    run->add_option("scene", scene_path, "scene TOML file")->required();
    run->add_option("--out,-o", out_dir, "output directory (default: runs/<scene name>)");
    run->add_option("--set", sets, "override a key: section.key=value (repeatable)");
    run->add_flag("--resume", resume,
                  "continue from OUT/checkpoint.bin (sweeps, ensembles: every one that exists)");
    std::vector<std::string> reuse;
    run->add_option("--reuse", reuse,
                    "sweeps: copy a point from a finished run of the same scene (name aside) "
                    "under DIR, DIR/*/ or DIR/*/*/ instead of running it (repeatable)")
        ->check(CLI::ExistingDirectory);
    std::vector<long> points;
    run->add_option("--points", points,
                    "sweeps: run only these points (indices, as in sweep.json), in this order, "
                    "e.g. --points 12,14; the others are left as they are")
        ->delimiter(',');
    int jobs = 0;
    run->add_option("--jobs,-j", jobs,
                    "local worker processes for the sweep points (or, for one scene, its DEM "
                    "realizations); default: one per core where each runs on one thread "
                    "(small DEM boxes), else 1; not with mpirun, where the ranks are the "
                    "workers")
        ->check(CLI::Range(1, 4096));
    // Hidden: how a --jobs parent starts its workers (pipeline/sweep_workers.hpp).
    pipeline::WorkerRole role;
    run->add_option("--worker-point", role.point)->group("");
    run->add_option("--worker-realization", role.realization)->group("");
    run->add_option("--worker-record", role.record)->group("");

    auto* clo = app.add_subcommand("closures", "evaluate the KTGM closures at one state");
    double phi = 0, T = 0, e = 0.9, phi_max = -1, stokes = -1;
    std::string g0_name = "carnahan-starling";
    bool as_json = false;
    clo->add_option("--phi", phi, "solid volume fraction")->required();
    clo->add_option("--temperature", T, "granular temperature (dimensionless)")->required();
    clo->add_option("--restitution", e, "coefficient of restitution")->required();
    clo->add_option("--g0", g0_name, "g0 model: " + closures::g0_names());
    clo->add_option("--phi-max", phi_max, "packing limit of diverging g0 forms");
    clo->add_option("--stokes", stokes, "Stokes number: also print the drag coefficient");
    clo->add_flag("--json", as_json, "print JSON");

    auto* uni = app.add_subcommand(
        "units", "convert dimensional inputs (SI) to the scene's dimensionless groups, or back");
    units::Dimensional dim;
    units::Dimensionless dl;
    bool to_dim = false;
    double e_units = 0.9;
    uni->add_option("--d-p", dim.d_p, "particle diameter [m]")->required();
    uni->add_option("--rho-s", dim.rho_s, "particle density [kg/m^3]")->required();
    uni->add_option("--g", dim.g, "gravity [m/s^2] (default 9.81)");
    uni->add_option("--mu-g", dim.mu_g, "gas viscosity [Pa s]");
    uni->add_option("--k-n", dim.k_n, "normal stiffness [N/m]");
    uni->add_option("--hamaker", dim.hamaker, "Hamaker constant [J]");
    uni->add_option("--delta-star", dim.delta_star, "minimum separation [m]");
    uni->add_option("--restitution", e_units, "for the collision time in seconds");
    uni->add_flag("--to-dimensional", to_dim,
                  "convert --stiffness/--stokes/--bond-number/--min-separation back to SI");
    uni->add_option("--stiffness", dl.stiffness, "k_n* (with --to-dimensional)");
    uni->add_option("--stokes", dl.stokes, "St (with --to-dimensional)");
    uni->add_option("--bond-number", dl.bond_number, "Bo (with --to-dimensional)");
    uni->add_option("--min-separation", dl.min_separation, "delta (with --to-dimensional)");

    auto* rep = app.add_subcommand("report", "write the report of a finished run directory");
    std::string rep_dir;
    rep->add_option("dir", rep_dir, "run directory (with results.h5 and summary.json)")->required();
    std::vector<std::string> rep_branches;
    rep->add_option("--branches", rep_branches,
                    "sweep reports: two-fluid runs with a continuation stage whose amplitude "
                    "branches are drawn beside the DEM's (e.g. runs of cases/tfm/isothermal-05X)")
        ->check(CLI::ExistingDirectory);
    auto* sta = app.add_subcommand(
        "status", "where the runs under a directory stand (checkpoints and summaries, read only)");
    std::string sta_dir;
    sta->add_option("dir", sta_dir, "a run, sweep or ensemble directory")->required();
    auto* docs = app.add_subcommand(
        "scene-docs", "print docs/scenes.md, generated from the scene schema (scene_schema.cpp)");
    // -q/--quiet is the top-level flag; each subcommand lets it through, so `bedwave run X -q`
    // and `bedwave -q run X` both work.
    for (CLI::App* sub : {run, clo, uni, rep, sta, docs}) sub->fallthrough();

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& ex) {
        const int code = app.exit(ex);
        return code == 0 ? 0 : 2;
    }
    Progress::set_global_quiet(quiet);
    try {
        if (*clo) return closures_command(phi, T, e, g0_name, phi_max, stokes, as_json);
        if (*rep) return report_command(rep_dir, rep_branches);
        if (*sta) return status_command(sta_dir);
        if (*docs) {
            std::cout << schema::scene_docs_markdown();
            return 0;
        }
        if (*uni) return units_command(dim, dl, to_dim, e_units);
        if (*run) {
            if (!out_dir.empty() && std::filesystem::exists(out_dir) &&
                !std::filesystem::is_directory(out_dir)) {
                throw InputError("--out", '"' + out_dir + '"',
                                 "a directory to write into (this path is an existing file)");
            }
            std::vector<Override> ov;
            for (const auto& s : sets) ov.push_back(parse_override(s));
            pipeline::RunOptions opt;
            opt.out_dir = out_dir;
            opt.resume = resume;
            opt.quiet = quiet;
            opt.jobs = jobs;
            opt.reuse = reuse;
            opt.points = points;
            opt.worker.scene_path = scene_path;
            opt.worker.sets = sets;
            if (role.point >= 0 || role.realization >= 0) {
                if (out_dir.empty()) throw InputError("--out", "(missing)", "a directory (worker)");
                return pipeline::run_worker(scene_path, ov, opt, role);
            }
            const int failed = pipeline::run_scene_file(scene_path, ov, opt);
            return failed == 0 ? 0 : 1;
        }
    } catch (const InputError& ex) {
        std::fprintf(stderr, "bedwave: error: %s\n", ex.what());
        return 2;
    } catch (const RunError& ex) {
        std::fprintf(stderr, "bedwave: run failed: %s\n", ex.what());
        return 1;
    } catch (const std::exception& ex) {
        std::fprintf(stderr, "bedwave: run failed: %s\n", ex.what());
        return 1;
    }
    return 0;
}

}  // namespace bedwave::app
