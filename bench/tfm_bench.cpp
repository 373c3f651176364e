// Two-fluid work-precision benchmark (SPEC 9) and Hopf-point maps (docs/numerics.md).
//
//   bedwave_tfm_bench [--quick]      work-precision tables, BVP timing, branch timing
//   bedwave_tfm_bench --map          k_c over phi_avg (ktgm, every g0) and over T (isothermal)
//   bedwave_tfm_bench --scene FILE   run_tfm on a scene (the "tfm" stage without app/), prints
//                                    the outcome line
//   bedwave_tfm_bench --branch FILE  continue_from_hopf on a scene, prints the branch table
//
// Test problem: ktgm, Lun-Savage g0, e = 0.9, St = 55, phi_avg = 0.36, gas production on; the
// wave of the branch from the Hopf point (lambda_c ~ 16.9) nearest lambda = 18. The reference is
// that wave solved as a BVP on kRefCells cells. Errors (convergence.hpp): phase-aligned L1 of phi
// and |c - c_ref|.
//  - BVP rows: solve_travelling_wave on N cells (guess: the reference averaged onto N cells),
//    error against the BVP reference: the discretisation error of the travelling wave.
//  - time-integrator rows: convergence_study (its own fine IDA reference run): from the BVP wave
//    averaged onto each grid, integrated in the frame of the reference speed for t_end; the error
//    is the discretisation + time-integration error of the profile after t_end.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "continuum/continuation.hpp"
#include "continuum/convergence.hpp"
#include "continuum/stability.hpp"
#include "continuum/tfm_run.hpp"
#include "continuum/travelling_wave.hpp"
#include "core/errors.hpp"
#include "core/scene.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

TfmParams test_params() {
    TfmParams p;
    p.model = TfmModel::Ktgm;
    p.ktgm.restitution = 0.9;
    p.ktgm.g0 = closures::G0Kind::LunSavage;
    p.ktgm.phi_max = 0.63;
    p.fric.phi_max = 0.63;
    p.stokes = 55.0;
    p.phi_avg = 0.36;
    p.length = 18.0;
    return p;
}

// Block average (fine N a multiple of coarse N) or periodic linear interpolation otherwise of
// the conserved state u (cell-interleaved, nvar per cell).
std::vector<double> resample(const std::vector<double>& u, int nvar, int n_to) {
    const int n_from = static_cast<int>(u.size()) / nvar;
    std::vector<double> out(static_cast<std::size_t>(n_to * nvar), 0.0);
    if (n_from % n_to == 0) {
        const int r = n_from / n_to;
        for (int i = 0; i < n_to; ++i)
            for (int q = 0; q < r; ++q)
                for (int k = 0; k < nvar; ++k)
                    out[static_cast<std::size_t>(i * nvar + k)] +=
                        u[static_cast<std::size_t>((i * r + q) * nvar + k)] / r;
        return out;
    }
    for (int i = 0; i < n_to; ++i) {
        const double x = (i + 0.5) * n_from / static_cast<double>(n_to) - 0.5;
        const double fl = std::floor(x);
        const double w = x - fl;
        const int i0 = ((static_cast<int>(fl) % n_from) + n_from) % n_from;
        const int i1 = (i0 + 1) % n_from;
        for (int k = 0; k < nvar; ++k)
            out[static_cast<std::size_t>(i * nvar + k)] =
                (1.0 - w) * u[static_cast<std::size_t>(i0 * nvar + k)] +
                w * u[static_cast<std::size_t>(i1 * nvar + k)];
    }
    return out;
}

// The branch wave nearest L = 18, refined by Newton on successively finer grids up to `cells`.
TravellingWave reference_wave(int cells, double* branch_wall) {
    const TfmParams p = test_params();
    ContinuationOptions opt;
    opt.lambda_max = 20.0;
    opt.compute_stability = false;
    const Branch b = continue_from_hopf(p, 64, opt);
    if (branch_wall) *branch_wall = b.wall_s;
    if (b.waves.empty()) throw RunError("reference wave: empty branch: " + b.stop_reason);
    const TravellingWave* best = &b.waves.front();
    for (const auto& w : b.waves)
        if (std::abs(w.wavelength() - 18.0) < std::abs(best->wavelength() - 18.0)) best = &w;
    TravellingWave w = *best;
    // Fix the wavelength exactly at 18 and refine.
    TfmParams p18 = w.params;
    p18.length = 18.0;
    w = solve_travelling_wave(p18, w.cells, w.u, w.j, w.c);
    for (int n = 2 * w.cells; n <= cells; n *= 2) {
        w = solve_travelling_wave(p18, n, resample(w.u, p18.nvar(), n), w.j, w.c);
        if (!w.converged)
            throw RunError("reference wave at N = " + std::to_string(n) + ": " + w.message);
    }
    return w;
}

int work_precision(bool quick) {
    const auto t_all = std::chrono::steady_clock::now();
    const int ref_cells = quick ? 256 : 1024;
    double branch_wall = 0.0;
    const TravellingWave ref = reference_wave(ref_cells, &branch_wall);
    std::printf("# Test problem: ktgm, lun-savage, e 0.9, St 55, phi_avg 0.36, L 18\n");
    std::printf("BVP reference: N = %d, c = %.8f, amplitude = %.6f, residual %.1e, wall %.3f s\n",
                ref_cells, ref.c, ref.amplitude, ref.residual, ref.wall_s);

    // ---- BVP rows ----
    std::printf("\n## BVP (solve_travelling_wave, guess = reference averaged onto N)\n");
    std::printf("   N    newton  wall_s     L1(phi)     order   |c - c_ref|  order\n");
    const std::vector<int> bvp_cells =
        quick ? std::vector<int>{32, 64, 128} : std::vector<int>{32, 64, 128, 256, 512};
    double pe = 0.0, pc = 0.0;
    const int nv = ref.params.nvar();
    for (int n : bvp_cells) {
        const auto guess = resample(ref.u, nv, n);
        const TravellingWave w = solve_travelling_wave(ref.params, n, guess, ref.j, ref.c);
        if (!w.converged) {
            std::printf("%5d  FAILED: %s\n", n, w.message.c_str());
            continue;
        }
        const double e = aligned_l1_error(w.phi(), ref.phi(), ref.params.length);
        const double ec = std::abs(w.c - ref.c);
        std::printf("%5d %6d %9.4f %11.3e %7.2f %12.3e %6.2f\n", n, w.newton_iterations, w.wall_s,
                    e, pe > 0 ? std::log2(pe / e) : 0.0, ec, pc > 0 ? std::log2(pc / ec) : 0.0);
        pe = e;
        pc = ec;
    }

    // ---- time to a travelling wave to 1e-6 in phi ----
    // From the Hopf point to the L = 18 wave on N = 128 with the phi profile converged to 1e-6
    // (Newton tolerance 1e-6 on the max-norm residual; the change of phi in the last step is
    // below it): the branch (N = 64, no stability) plus the fixed-L solve at N = 128.
    {
        const auto t0 = std::chrono::steady_clock::now();
        ContinuationOptions opt;
        opt.lambda_max = 20.0;
        opt.compute_stability = false;
        opt.keep_profiles = true;
        const Branch b = continue_from_hopf(test_params(), 64, opt);
        const TravellingWave* best = &b.waves.front();
        for (const auto& w : b.waves)
            if (std::abs(w.wavelength() - 18.0) < std::abs(best->wavelength() - 18.0)) best = &w;
        TfmParams p18 = best->params;
        p18.length = 18.0;
        TravellingWaveOptions to;
        to.tolerance = 1e-6;
        const TravellingWave w =
            solve_travelling_wave(p18, 128, resample(best->u, nv, 128), best->j, best->c, to);
        const double wall = seconds_since(t0);
        std::printf(
            "\ntime to the L = 18 travelling wave (Hopf -> branch N=64 -> Newton N=128, tol 1e-6): "
            "%.3f s (converged %d, residual %.1e, c = %.6f)\n",
            wall, w.converged ? 1 : 0, w.residual, w.c);
    }

    // ---- 30-point branch ----
    for (bool stab : {false, true}) {
        ContinuationOptions opt;
        opt.lambda_min = 4.5;
        opt.lambda_max = 200.0;
        opt.max_points = 30;
        opt.compute_stability = stab;
        const auto t0 = std::chrono::steady_clock::now();
        const Branch b = continue_from_hopf(test_params(), 64, opt);
        std::printf(
            "30-point branch (N = 64, stability %s): %zu points, lambda %.2f..%.2f, "
            "%.3f s (%s)\n",
            stab ? "on" : "off", b.points.size(), b.points.empty() ? 0.0 : b.points.front().lambda,
            b.points.empty() ? 0.0 : b.points.back().lambda, seconds_since(t0),
            b.stop_reason.c_str());
    }

    // ---- time integrators ----
    const InitialState init = [&](const FiniteVolume1D& fv) {
        return resample(ref.u, nv, fv.cells());
    };
    for (const std::string scheme : {"bdf", "arkimex"}) {
        ConvergenceOptions co;
        co.cells = quick ? std::vector<int>{32, 64} : std::vector<int>{32, 64, 128};
        co.rtols = quick ? std::vector<double>{1e-6} : std::vector<double>{1e-4, 1e-6, 1e-8};
        co.integrators = scheme == "bdf" ? std::vector<std::string>{"ida", "petsc"}
                                         : std::vector<std::string>{"petsc"};
        co.petsc_scheme = scheme;
        co.reference_cells = quick ? 128 : 512;
        co.reference_rtol = quick ? 1e-8 : 1e-9;
        co.t_end = quick ? 5.0 : 20.0;
        co.output_interval = quick ? 0.5 : 1.0;
        co.frame_speed = ref.c;
        const auto t0 = std::chrono::steady_clock::now();
        try {
            const ConvergenceTable t = convergence_study(ref.params, init, co);
            std::printf(
                "\n## time integration (petsc scheme %s), t_end %.1f, co-moving frame c = %.6f\n%s",
                scheme.c_str(), co.t_end, ref.c, t.format().c_str());
        } catch (const std::exception& e) {
            std::printf("\n## time integration (petsc scheme %s): FAILED: %s\n", scheme.c_str(),
                        e.what());
        }
        std::printf("(study wall %.2f s)\n", seconds_since(t0));
    }
    std::printf("\nbenchmark wall %.2f s (reference branch %.2f s)\n", seconds_since(t_all),
                branch_wall);
    return 0;
}

void print_map(const std::vector<HopfMapPoint>& rows, const char* xname) {
    std::printf("%-18s %8s %10s %12s %10s  %s\n", "g0", xname, "k_c", "lambda_c", "c_c", "note");
    for (const auto& r : rows) {
        if (r.k_critical)
            std::printf("%-18s %8.4g %10.5f %12.4f %10.5f\n", r.g0.c_str(), r.x, *r.k_critical,
                        *r.lambda_critical, r.phase_speed);
        else
            std::printf("%-18s %8.4g %10s %12s %10s  %s\n", r.g0.c_str(), r.x, "none", "-", "-",
                        r.message.c_str());
    }
}

int hopf_maps() {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<double> phis;
    for (int i = 0; i <= 14; ++i) phis.push_back(0.30 + 0.02 * i);
    const std::vector<std::string> g0s = {"carnahan-starling", "bagnold", "lun-savage", "ma-ahmadi",
                                          "torquato"};
    TfmParams p = test_params();
    std::printf("## ktgm (gas production on), e 0.9, St 55; k in [0.01, 3], 200 samples\n");
    print_map(hopf_map_phi_avg(p, phis, g0s, 0.01, 3.0, 200), "phi_avg");
    std::vector<double> Ts = {1e-6, 1e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1, 3e-1, 1.0};
    for (const std::string g0 : {"carnahan-starling", "lun-savage"}) {
        for (double phi : {0.44, 0.54, 0.56, 0.58}) {
            TfmParams q = p;
            q.model = TfmModel::Isothermal;
            q.ktgm.g0 = closures::g0_model(g0).kind;
            q.ktgm.phi_max = 0.63;
            q.fric.phi_max = 0.63;
            q.phi_avg = phi;
            std::printf("\n## isothermal, g0 %s, phi_max 0.63, phi_avg %.2f; k in [0.01, 6]\n",
                        g0.c_str(), phi);
            print_map(hopf_map_temperature(q, Ts, 0.01, 6.0, 300), "T");
        }
    }
    std::printf("\nmap wall %.2f s\n", seconds_since(t0));
    return 0;
}

int scene_point(const std::string& label, const Scene& s) {
    TfmRunOptions o;
    o.quiet = true;
    o.throw_on_failure = false;
    const auto r = run_tfm(s, o);
    std::printf(
        "%s: integrator %s, cells %d, completed %d, t_reached %.3f, wall %.2f s, steps %ld, "
        "rejected %ld%s%s\n",
        label.c_str(), r.integrator.c_str(), r.cells, r.completed ? 1 : 0, r.t_reached, r.wall_s,
        r.stats.steps, r.stats.rejected_steps, r.completed ? "" : ", failure: ", r.failure.c_str());
    std::printf(
        "  uniform j0 %.6g T0 %.6g; wave present %d speed %.5f amplitude %.5f plateau %.5f "
        "phi_min %.5f wavelength %.3f (threshold %.4f)\n",
        r.j0, r.T0, r.wave.present ? 1 : 0, r.wave.speed, r.wave.amplitude, r.wave.phi_plateau,
        r.wave.phi_min, r.wave.wavelength, r.wave.threshold);
    std::fflush(stdout);
    return r.completed ? 0 : 1;
}

// Every sweep point of the scene (one without [sweep]).
int scene_run(const std::string& path) {
    int rc = 0;
    for (const SweepPoint& pt : expand_sweep_file(path)) {
        try {
            rc |= scene_point(path + (pt.label.empty() ? "" : " [" + pt.label + "]"), pt.scene);
        } catch (const std::exception& e) {
            std::printf("%s [%s]: stopped: %s\n", path.c_str(), pt.label.c_str(), e.what());
            rc = 1;
        }
    }
    return rc;
}

// The continuation stage's branch as a table (no HDF5 reader needed to read it).
int branch_run(const std::string& path) {
    const Scene s = parse_scene_file(path);
    const TfmParams p = TfmParams::from_scene(s);
    const ContinuationOptions opt = ContinuationOptions::from_scene(s);
    const Branch b = continue_from_hopf(p, s.tfm.cells, opt);
    std::printf("%s: %s\n  %zu points, %.3f s, stop: %s\n", path.c_str(),
                b.stability_message.c_str(), b.points.size(), b.wall_s, b.stop_reason.c_str());
    std::printf("  lambda     amplitude  speed      plateau    phi_min    stable\n");
    for (const auto& pt : b.points)
        std::printf("  %8.3f %10.5f %10.5f %10.5f %10.5f %6s\n", pt.lambda, pt.amplitude, pt.speed,
                    pt.phi_plateau, pt.phi_min, pt.stable ? (*pt.stable ? "yes" : "no") : "?");
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        if (argc >= 2 && std::strcmp(argv[1], "--map") == 0) return hopf_maps();
        if (argc >= 3 && std::strcmp(argv[1], "--scene") == 0) return scene_run(argv[2]);
        if (argc >= 3 && std::strcmp(argv[1], "--branch") == 0) return branch_run(argv[2]);
        const bool quick = argc >= 2 && std::strcmp(argv[1], "--quick") == 0;
        return work_precision(quick);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bedwave_tfm_bench: %s\n", e.what());
        return 1;
    }
}
