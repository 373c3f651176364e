#include "continuum/tfm_run.hpp"
#include "core/periodic.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include "continuum/ida_integrator.hpp"
#include "continuum/petsc_integrator.hpp"
#include "continuum/uniform.hpp"
#include "core/h5.hpp"
#include "core/progress.hpp"
#include "core/scene.hpp"
#include "core/wave_shape.hpp"

namespace bedwave::continuum {

namespace {

// The integrator registry: one row per tfm.integrator name. To add a backend: a class deriving
// from TimeIntegrator in its own file, a row here, and its name (with its schemes, if any) in
// kIntegrators of core/scene_schema.cpp, which the scene's allowed names come from
// (test Registry.EveryIntegratorOfTheSceneIsBuilt checks that the two agree).
struct IntegratorRow {
    const char* name;
    std::unique_ptr<TimeIntegrator> (*make)();
};
constexpr IntegratorRow kIntegratorTable[] = {
    {"ida", []() -> std::unique_ptr<TimeIntegrator> { return std::make_unique<IdaIntegrator>(); }},
    {"petsc",
     []() -> std::unique_ptr<TimeIntegrator> {
         return std::make_unique<PetscIntegrator>(PetscComm::World);
     }},
};

}  // namespace

std::vector<std::string> integrator_names() {
    std::vector<std::string> v;
    for (const auto& row : kIntegratorTable) v.emplace_back(row.name);
    return v;
}

std::unique_ptr<TimeIntegrator> make_integrator(const std::string& name) {
    for (const auto& row : kIntegratorTable)
        if (name == row.name) return row.make();
    std::string allowed;
    for (const auto& row : kIntegratorTable)
        allowed += (allowed.empty() ? "\"" : " | \"") + std::string(row.name) + "\"";
    throw InputError("tfm.integrator", name, allowed);
}

namespace {

using periodic::mean;

std::vector<double> profile_from_file(const Scene& s, const FiniteVolume1D& fv) {
    const std::string& path = s.tfm.initial_profile;
    std::vector<double> zs, ph;
    try {
        H5In in(path);
        zs = in.read("/dem/profiles/z");
        ph = in.read("/dem/profiles/phi");
    } catch (const std::exception& e) {
        throw InputError("tfm.initial_profile", path,
                         std::string("a results.h5 with /dem/profiles/{z,phi} (") + e.what() + ")");
    }
    if (zs.size() < 2 || zs.size() != ph.size() || !std::is_sorted(zs.begin(), zs.end())) {
        throw InputError("tfm.initial_profile", path,
                         "/dem/profiles/z sorted, same length as phi, >= 2 points");
    }
    // One period: the samples are cell centres of a uniform profile grid.
    const double dzp = (zs.back() - zs.front()) / static_cast<double>(zs.size() - 1);
    const double period = zs.back() - zs.front() + dzp;
    std::vector<double> phi(static_cast<std::size_t>(fv.cells()));
    const double L = fv.params().length;
    for (int i = 0; i < fv.cells(); ++i) {
        const double zp = zs.front() - 0.5 * dzp + fv.z(i) / L * period;
        phi[static_cast<std::size_t>(i)] = periodic::interp_sorted(zs, ph, period, zp);
    }
    const double scale = fv.params().phi_avg / mean(phi);
    for (double& x : phi) x *= scale;
    const auto [mn, mx] = std::minmax_element(phi.begin(), phi.end());
    if (!(*mn > 0.0) || !(*mx < fv.params().ktgm.phi_max)) {
        throw InputError("tfm.initial_profile", path,
                         "a profile inside (0, tfm.phi_max) after rescaling to box.phi_avg "
                         "(range " +
                             std::to_string(*mn) + " .. " + std::to_string(*mx) + ")");
    }
    return phi;
}

}  // namespace

std::vector<double> initial_state(const Scene& s, const FiniteVolume1D& fv) {
    const TfmParams& p = fv.params();
    const UniformState us = uniform_state(p);
    if (!p.isothermal() && us.cold) {
        throw InputError("tfm.gas_production", "false",
                         "true for tfm.model = \"ktgm\" (without J_prod the uniform state has "
                         "T0 = 0: no pressure, no viscosity; use the isothermal model)");
    }
    const auto n = static_cast<std::size_t>(fv.cells());
    std::vector<double> phi(n, p.phi_avg), v(n, 0.0), T(n, us.T);
    if (!s.tfm.initial_profile.empty()) {
        phi = profile_from_file(s, fv);
    } else if (s.tfm.perturbation > 0.0) {
        std::mt19937_64 rng(s.tfm.seed);
        std::uniform_real_distribution<double> uni(-1.0, 1.0);
        const double eps = s.tfm.perturbation;
        for (std::size_t i = 0; i < n; ++i) {
            const double z = fv.z(static_cast<int>(i));
            phi[i] = p.phi_avg *
                     (1.0 + eps * (std::cos(2.0 * closures::kPi * z / p.length) + 0.1 * uni(rng)));
        }
        const double shift = p.phi_avg - mean(phi);  // exact mean: the constraint uses phi_avg
        for (double& x : phi) x += shift;
    }
    return fv.pack(phi, v, p.isothermal() ? std::vector<double>{} : T);
}

std::complex<double> fourier_coefficient(const std::vector<double>& phi, double length, int n) {
    const std::size_t N = phi.size();
    const double dz = length / static_cast<double>(N);
    std::complex<double> c = 0.0;
    for (std::size_t i = 0; i < N; ++i) {
        const double z = (static_cast<double>(i) + 0.5) * dz;
        c += phi[i] * std::polar(1.0, -2.0 * closures::kPi * n * z / length);
    }
    return c * dz;
}

WaveSummary analyse_wave(const std::vector<TfmSnapshot>& snaps, double length,
                         double initial_amplitude) {
    WaveSummary w;
    w.threshold = std::max(0.01, 10.0 * initial_amplitude);
    if (snaps.empty()) return w;
    const auto& last = snaps.back().phi;
    const auto [mn, mx] = std::minmax_element(last.begin(), last.end());
    w.amplitude = *mx - *mn;
    w.phi_min = *mn;
    w.phi_plateau = plateau_phi(last, *mx);
    // Dominant mode of the last profile.
    const int nmax = static_cast<int>(last.size()) / 2;
    double best = -1.0;
    for (int n = 1; n <= nmax; ++n) {
        const double a = std::abs(fourier_coefficient(last, length, n));
        if (a > best) {
            best = a;
            w.mode = n;
        }
    }
    w.wavelength = length / w.mode;
    // Speed: least squares slope of the unwrapped phase over the last 20 % (>= 3 snapshots).
    const std::size_t m = snaps.size();
    const std::size_t k0 = m >= 3 ? std::min(m - 3, m - std::max<std::size_t>(3, m / 5)) : 0;
    if (m - k0 >= 2) {
        std::vector<double> t, th;
        double prev = 0.0, offset = 0.0;
        for (std::size_t k = k0; k < m; ++k) {
            double a = std::arg(fourier_coefficient(snaps[k].phi, length, w.mode));
            if (k > k0) {
                while (a + offset - prev > closures::kPi) offset -= 2.0 * closures::kPi;
                while (a + offset - prev < -closures::kPi) offset += 2.0 * closures::kPi;
            }
            prev = a + offset;
            t.push_back(snaps[k].t);
            th.push_back(prev);
        }
        const double tm = mean(t), thm = mean(th);
        double num = 0.0, den = 0.0;
        for (std::size_t k = 0; k < t.size(); ++k) {
            num += (t[k] - tm) * (th[k] - thm);
            den += (t[k] - tm) * (t[k] - tm);
        }
        const double slope = den > 0.0 ? num / den : 0.0;
        w.speed = -length / (2.0 * closures::kPi * w.mode) * slope;
        // The phase is sampled once per output interval: a change of more than ~0.8 pi per
        // interval cannot be told from its alias (the speed may even come out with the wrong
        // sign). Flag it rather than report a wrong speed silently.
        const double dt_out = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
        w.speed_resolved = std::abs(slope) * dt_out < 0.8 * closures::kPi;
        // A wave that persists: amplitude not decaying over the window (subcritical search
        // from a large disturbance, where growth by 10x is impossible).
        const auto amp_of = [](const std::vector<double>& phi) {
            const auto [lo, hi] = std::minmax_element(phi.begin(), phi.end());
            return *hi - *lo;
        };
        const double a0 = amp_of(snaps[k0].phi);
        w.persisting = w.amplitude >= 0.01 && w.amplitude >= 0.95 * a0;
    }
    w.present = w.amplitude > w.threshold || w.persisting;
    return w;
}

TfmRunResult run_tfm(const FiniteVolume1D& fv, const std::vector<double>& u0,
                     const std::string& integrator, const IntegratorOptions& iopt,
                     const TfmRunOptions& opt) {
    const auto t_start = std::chrono::steady_clock::now();
    auto res = std::make_shared<TfmRunResult>();
    res->params = fv.params();
    res->cells = fv.cells();
    res->integrator = integrator;
    for (int i = 0; i < fv.cells(); ++i) res->z.push_back(fv.z(i));
    const UniformState us = uniform_state(fv.params());
    res->j0 = us.j;
    res->T0 = us.T;
    {
        double mn = u0[0], mx = u0[0];
        for (int i = 0; i < fv.cells(); ++i) {
            mn = std::min(mn, u0[static_cast<std::size_t>(i * fv.nvar())]);
            mx = std::max(mx, u0[static_cast<std::size_t>(i * fv.nvar())]);
        }
        res->initial_amplitude = mx - mn;
    }

    auto backend = make_integrator(integrator);
    Progress progress("tfm", iopt.t_end, opt.quiet);
    auto on_snap = [&](const Snapshot& s) {
        progress.update(s.t);
        return true;
    };
    IntegrationResult ir = backend->integrate(fv, u0, iopt, on_snap);
    progress.finish();

    for (const Snapshot& s : ir.snapshots) {
        TfmSnapshot ts;
        ts.t = s.t;
        ts.j = s.j;
        for (int i = 0; i < fv.cells(); ++i) {
            const CellState c = fv.cell(s.u.data(), i);
            ts.phi.push_back(c.phi);
            ts.v.push_back(c.v);
            ts.T.push_back(c.T);
        }
        ts.mass = fv.total_mass(s.u.data());
        ts.momentum = fv.total_momentum(s.u.data());
        res->snapshots.push_back(std::move(ts));
    }
    res->stats = ir.stats;
    res->completed = ir.completed;
    res->t_reached = ir.t_reached;
    res->failure = ir.failure;
    res->wave = analyse_wave(res->snapshots, fv.params().length, res->initial_amplitude);
    res->wave.speed += iopt.frame_speed;  // analyse_wave sees the moving frame: back to lab
    res->wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    if (!res->completed && opt.throw_on_failure) {
        const std::string msg = "tfm (" + integrator +
                                ") stopped at t = " + std::to_string(res->t_reached) + " of " +
                                std::to_string(iopt.t_end) + ": " + res->failure;
        throw TfmRunError(msg, res);
    }
    return std::move(*res);
}

void write_tfm_results(H5Out& out, const TfmRunResult& r) {
    out.write("/tfm/z", r.z, "d_p");
    std::vector<double> t, j, mass, mom, phi, v, T;
    for (const TfmSnapshot& s : r.snapshots) {
        t.push_back(s.t);
        j.push_back(s.j);
        mass.push_back(s.mass);
        mom.push_back(s.momentum);
        phi.insert(phi.end(), s.phi.begin(), s.phi.end());
        v.insert(v.end(), s.v.begin(), s.v.end());
        T.insert(T.end(), s.T.begin(), s.T.end());
    }
    const std::size_t rows = r.snapshots.size(), cols = r.z.size();
    out.write("/tfm/t", t, "sqrt(d_p/g)");
    out.write("/tfm/j", j, "sqrt(g d_p)");
    out.write("/tfm/mass", mass, "d_p (Int phi dz)");
    out.write("/tfm/momentum", mom, "d_p sqrt(g d_p) (Int phi v dz)");
    if (rows > 0) {
        out.write_2d("/tfm/phi", phi, rows, cols, "1");
        out.write_2d("/tfm/v", v, rows, cols, "sqrt(g d_p)");
        out.write_2d("/tfm/T", T, rows, cols, "g d_p");
    }
    out.write_scalar("/tfm/uniform/superficial_velocity", r.j0, "sqrt(g d_p)");
    out.write_scalar("/tfm/uniform/temperature", r.T0, "g d_p");
    const WaveSummary& w = r.wave;
    out.write_scalar("/tfm/wave/present", w.present ? 1 : 0);
    out.write_scalar("/tfm/wave/speed", w.speed, "sqrt(g d_p)");
    out.write_scalar("/tfm/wave/amplitude", w.amplitude, "1");
    out.write_scalar("/tfm/wave/phi_plateau", w.phi_plateau, "1");
    out.write_scalar("/tfm/wave/phi_min", w.phi_min, "1");
    out.write_scalar("/tfm/wave/wavelength", w.wavelength, "d_p");
    out.write_scalar("/tfm/wave/threshold", w.threshold, "1");
    const SolverStats& st = r.stats;
    out.write_scalar("/tfm/solver/steps", st.steps);
    out.write_scalar("/tfm/solver/rejected_steps", st.rejected_steps);
    out.write_scalar("/tfm/solver/nonlinear_iterations", st.nonlinear_iterations);
    out.write_scalar("/tfm/solver/nonlinear_failures", st.nonlinear_failures);
    out.write_scalar("/tfm/solver/linear_iterations", st.linear_iterations);
    out.write_scalar("/tfm/solver/jacobian_evaluations", st.jacobian_evaluations);
    out.write_scalar("/tfm/solver/rhs_evaluations", st.rhs_evaluations);
    out.write_scalar("/tfm/solver/wall_s", r.wall_s, "s");
    out.set_attribute("/tfm", "integrator", r.integrator);
    out.set_attribute("/tfm", "model", r.params.isothermal() ? "isothermal" : "ktgm");
    out.set_attribute("/tfm", "gas_production",
                      r.params.isothermal() ? "n/a" : (r.params.gas_production ? "true" : "false"));
    out.set_attribute("/tfm", "completed", r.completed ? "true" : "false");
    out.set_attribute("/tfm", "failure", r.failure);
}

json::Value tfm_summary(const TfmRunResult& r) {
    json::Value o = json::Value::object();
    o["wall_s"] = r.wall_s;
    o["model"] = r.params.isothermal() ? "isothermal" : "ktgm";
    o["gas_production"] = r.params.gas_production;
    o["cells"] = r.cells;
    o["uniform"]["superficial_velocity"] = r.j0;
    o["uniform"]["temperature"] = r.T0;
    const WaveSummary& w = r.wave;
    o["wave"]["present"] = w.present;
    o["wave"]["speed"] = w.speed;
    o["wave"]["amplitude"] = w.amplitude;
    o["wave"]["phi_plateau"] = w.phi_plateau;
    o["wave"]["phi_min"] = w.phi_min;
    o["wave"]["wavelength"] = w.wavelength;
    o["wave"]["threshold"] = w.threshold;
    o["wave"]["persisting"] = w.persisting;
    o["wave"]["speed_resolved"] = w.speed_resolved;
    const SolverStats& st = r.stats;
    o["solver"]["integrator"] = r.integrator;
    o["solver"]["steps"] = st.steps;
    o["solver"]["rejected_steps"] = st.rejected_steps;
    o["solver"]["nonlinear_iterations"] = st.nonlinear_iterations;
    o["solver"]["nonlinear_failures"] = st.nonlinear_failures;
    o["solver"]["linear_iterations"] = st.linear_iterations;
    o["solver"]["jacobian_evaluations"] = st.jacobian_evaluations;
    o["solver"]["rhs_evaluations"] = st.rhs_evaluations;
    o["completed"] = r.completed;
    o["t_reached"] = r.t_reached;
    o["failure"] = r.failure;
    return o;
}

TfmRunResult run_tfm(const Scene& s, const TfmRunOptions& opt) {
    const TfmParams p = TfmParams::from_scene(s);
    const FiniteVolume1D fv(p, s.tfm.cells);
    const std::vector<double> u0 = initial_state(s, fv);
    IntegratorOptions io;
    io.rtol = s.tfm.rtol;
    io.atol = s.tfm.atol;
    io.t_end = s.tfm.t_end;
    io.output_interval = s.tfm.output_interval;
    io.petsc_scheme = s.tfm.petsc_scheme;
    return run_tfm(fv, u0, s.tfm.integrator, io, opt);
}

}  // namespace bedwave::continuum
