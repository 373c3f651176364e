#include "continuum/convergence.hpp"

#include <cmath>
#include <complex>
#include <cstdio>
#include <sstream>

#include "continuum/tfm_run.hpp"
#include "core/periodic.hpp"

namespace bedwave::continuum {

namespace {

std::vector<double> phi_profile(const FiniteVolume1D& fv, const std::vector<double>& u) {
    std::vector<double> phi(static_cast<std::size_t>(fv.cells()));
    for (int i = 0; i < fv.cells(); ++i)
        phi[static_cast<std::size_t>(i)] = u[static_cast<std::size_t>(i * fv.nvar())];
    return phi;
}

std::vector<TfmSnapshot> as_tfm_snapshots(const FiniteVolume1D& fv, const IntegrationResult& r) {
    std::vector<TfmSnapshot> out;
    for (const Snapshot& s : r.snapshots) {
        TfmSnapshot t;
        t.t = s.t;
        t.j = s.j;
        t.phi = phi_profile(fv, s.u);
        out.push_back(std::move(t));
    }
    return out;
}

}  // namespace

double aligned_l1_error(const std::vector<double>& phi, const std::vector<double>& phi_ref,
                        double length) {
    // Dominant mode of the reference.
    int mode = 1;
    double best = -1.0;
    for (int n = 1; n <= static_cast<int>(phi.size()) / 4; ++n) {
        const double a = std::abs(fourier_coefficient(phi_ref, length, n));
        if (a > best) {
            best = a;
            mode = n;
        }
    }
    const double th = std::arg(fourier_coefficient(phi, length, mode));
    const double th_ref = std::arg(fourier_coefficient(phi_ref, length, mode));
    const double shift = -(th - th_ref) * length / (2.0 * closures::kPi * mode);
    const auto n = phi.size();
    const double dz = length / static_cast<double>(n);
    const double dz_ref = length / static_cast<double>(phi_ref.size());
    constexpr int kSub = 8;
    double err = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        double avg = 0.0;
        for (int q = 0; q < kSub; ++q) {
            const double z = (static_cast<double>(i) + (q + 0.5) / kSub) * dz;
            avg += periodic::interp_uniform(phi_ref, 0.5 * dz_ref, dz_ref, z - shift) / kSub;
        }
        err += std::abs(phi[i] - avg) * dz;
    }
    return err / length;
}

ConvergenceTable convergence_study(const TfmParams& params, const InitialState& initial,
                                   const ConvergenceOptions& opt) {
    ConvergenceTable table;
    table.reference_cells = opt.reference_cells;
    table.reference_rtol = opt.reference_rtol;
    auto options_for = [&](double rtol) {
        IntegratorOptions io;
        io.rtol = rtol;
        io.atol = rtol * opt.atol_over_rtol;
        io.t_end = opt.t_end;
        io.output_interval = opt.output_interval;
        io.frame_speed = opt.frame_speed;
        io.petsc_scheme = opt.petsc_scheme;
        return io;
    };
    const FiniteVolume1D fv_ref(params, opt.reference_cells);
    auto ref_int = make_integrator(opt.reference_integrator);
    const IntegrationResult ref =
        ref_int->integrate(fv_ref, initial(fv_ref), options_for(opt.reference_rtol));
    if (!ref.completed) {
        throw RunError("convergence study: the reference run failed: " + ref.failure);
    }
    table.reference_wall_s = ref.stats.wall_s;
    const auto ref_snaps = as_tfm_snapshots(fv_ref, ref);
    table.reference_speed = analyse_wave(ref_snaps, params.length, 0.0).speed + opt.frame_speed;
    const std::vector<double>& phi_ref = ref_snaps.back().phi;

    for (const std::string& name : opt.integrators) {
        for (double rtol : opt.rtols) {
            double prev_err = 0.0;
            int prev_cells = 0;
            for (int cells : opt.cells) {
                ConvergenceRow row;
                row.integrator = name;
                row.cells = cells;
                row.rtol = rtol;
                const FiniteVolume1D fv(params, cells);
                auto integ = make_integrator(name);
                const IntegrationResult r = integ->integrate(fv, initial(fv), options_for(rtol));
                row.completed = r.completed;
                row.failure = r.failure;
                row.stats = r.stats;
                row.wall_s = r.stats.wall_s;
                if (r.completed) {
                    const auto snaps = as_tfm_snapshots(fv, r);
                    row.l1_error = aligned_l1_error(snaps.back().phi, phi_ref, params.length);
                    row.speed = analyse_wave(snaps, params.length, 0.0).speed + opt.frame_speed;
                    row.speed_error = std::abs(row.speed - table.reference_speed);
                    if (prev_cells > 0 && prev_err > 0.0 && row.l1_error > 0.0) {
                        row.observed_order = std::log(prev_err / row.l1_error) /
                                             std::log(static_cast<double>(cells) / prev_cells);
                    }
                    prev_err = row.l1_error;
                    prev_cells = cells;
                } else {
                    prev_cells = 0;
                }
                table.rows.push_back(std::move(row));
            }
        }
    }
    return table;
}

std::string ConvergenceTable::format() const {
    std::ostringstream os;
    char buf[256];
    std::snprintf(buf, sizeof buf, "reference: %d cells, rtol %.1e, speed %.6f, wall %.2f s\n",
                  reference_cells, reference_rtol, reference_speed, reference_wall_s);
    os << buf;
    os << "integrator  cells     rtol     wall_s   steps   L1(phi)    order  |dc|\n";
    for (const ConvergenceRow& r : rows) {
        if (!r.completed) {
            std::snprintf(buf, sizeof buf, "%-10s %6d %8.1e  FAILED: %s\n", r.integrator.c_str(),
                          r.cells, r.rtol, r.failure.c_str());
        } else {
            std::snprintf(buf, sizeof buf, "%-10s %6d %8.1e %9.3f %7ld %10.3e %6.2f %10.3e\n",
                          r.integrator.c_str(), r.cells, r.rtol, r.wall_s, r.stats.steps,
                          r.l1_error, r.observed_order, r.speed_error);
        }
        os << buf;
    }
    return os.str();
}

}  // namespace bedwave::continuum
