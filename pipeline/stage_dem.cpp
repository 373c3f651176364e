// Stage "dem": runs dem.realizations independent DEM realizations with the wave observers,
// pools them in the co-travelling frame and writes /dem/... to results.h5 and "dem" to
// summary.json (SPEC section 6).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

#include "core/errors.hpp"
#include "core/format.hpp"
#include "core/statistics.hpp"
#include "dem/observers.hpp"
#include "dem/run.hpp"
#include "dem/snapshots.hpp"
#include "pipeline/dem_backend.hpp"
#include "pipeline/mpi_env.hpp"
#include "pipeline/stage_impl.hpp"
#include "pipeline/sweep_realizations.hpp"

namespace bedwave::pipeline {

namespace {

// Units of the profile fields (dimensionless; the scale in words, for readers of the file).
const char* units_of(const std::string& name) {
    if (name == "phi" || name == "g_contact" || name == "dudz_over_sqrtT") return "1";
    if (name.rfind("u_", 0) == 0 || name == "upec_x") return "sqrt(g d_p)";
    if (name.rfind("T", 0) == 0) return "g d_p";
    if (name.rfind("sigma", 0) == 0 || name == "pressure") return "rho_s g d_p";
    if (name == "dudz") return "sqrt(g/d_p)";
    return "1";
}

void write_timeseries(H5Out& h5, const std::string& g, const dem::DemTimeSeries& ts) {
    h5.write(g + "/t", ts.t, "sqrt(d_p/g)");
    h5.write(g + "/temperature", ts.temperature, "g d_p");
    h5.write(g + "/kinetic_energy", ts.kinetic_energy, "rho_s d_p^3 g d_p");
    h5.write(g + "/superficial_velocity", ts.superficial_velocity, "sqrt(g d_p)");
    h5.write(g + "/superficial_velocity_grid", ts.superficial_velocity_grid, "sqrt(g d_p)");
    h5.write(g + "/pressure", ts.pressure, "rho_s g d_p");
}

void write_wave(H5Out& h5, const dem::WaveResult& w) {
    const auto& p = w.profiles;
    h5.write("/dem/profiles/z", p.z, "d_p");
    for (const auto& [name, f] : p.fields()) {
        h5.write("/dem/profiles/" + name, f->mean, units_of(name));
        h5.write("/dem/profiles/" + name + "_std", f->std, units_of(name));
        if (!f->sem.empty()) h5.write("/dem/profiles/" + name + "_sem", f->sem, units_of(name));
    }
    // The block-bootstrap resamples' profiles (R x points per field), from which compare/
    // derives the standard errors of its own numbers (sem = sd over the rows, times
    // sqrt(variance_correction); core/statistics.hpp).
    if (w.replicas.size() >= 2) {
        const std::size_t R = w.replicas.size(), n = p.z.size();
        for (const auto& [name, f] : p.fields()) {
            std::vector<double> flat;
            flat.reserve(R * n);
            for (const auto& rep : w.replicas) {
                for (const auto& [rn, rf] : rep.fields()) {
                    if (rn != name) continue;
                    flat.insert(flat.end(), rf->mean.begin(), rf->mean.end());
                }
            }
            if (flat.size() == R * n)
                h5.write_2d("/dem/bootstrap/" + name, flat, R, n, units_of(name));
        }
        std::vector<double> br;
        for (const auto& rep : w.replicas) {
            for (std::size_t i = 0; i < n; ++i)
                br.push_back(i < rep.branch.size() ? rep.branch[i] : 0.0);
        }
        h5.write_2d("/dem/bootstrap/branch", br, R, n, "-1 compaction, +1 dilation, 0 neither");
        h5.set_attribute("/dem/bootstrap", "method",
                         "block bootstrap: each row resamples the B blocks with replacement; "
                         "sem = sqrt(variance_correction) * sd over the rows");
        h5.set_attribute("/dem/bootstrap", "blocks", static_cast<long long>(w.errors.blocks));
        h5.set_attribute("/dem/bootstrap", "resamples", static_cast<long long>(R));
        h5.set_attribute("/dem/bootstrap", "block_time", w.errors.block_time);
        // compare/ scales the errors of its own numbers by the same factor.
        h5.set_attribute("/dem/bootstrap", "variance_correction", w.errors.variance_correction);
    }
    h5.write("/dem/profiles/branch", p.branch, "-1 compaction, +1 dilation, 0 neither");
    if (!p.g_shells.empty() && !p.g_shells.front().empty()) {
        const std::size_t rows = p.g_shells.size(), cols = p.g_shells.front().size();
        std::vector<double> flat;
        for (const auto& row : p.g_shells) flat.insert(flat.end(), row.begin(), row.end());
        h5.write_2d("/dem/profiles/g_shells", flat, rows, cols, "1 (shell n, point)");
    }
    h5.set_attribute("/dem/profiles", "frame",
                     "co-travelling: z in [0, wavelength), gravity to -z, wave to +z");
    h5.set_attribute("/dem/profiles", "snapshots", static_cast<long long>(p.snapshots));
    h5.write("/dem/wave/mode_spectrum", w.summary.mode_spectrum, "1 (time-mean |c_n|, n = 1..)");
    if (!w.phases.empty()) {
        std::vector<double> t, th;
        for (const auto& pt : w.phases.front()) {
            t.push_back(pt.t);
            th.push_back(pt.theta_unwrapped);
        }
        h5.write("/dem/timeseries/phase_t", t, "sqrt(d_p/g)");
        h5.write("/dem/timeseries/phase", th, "rad (unwrapped arg c_k*, first realization)");
    }
}

json::Value wave_json(const dem::WaveSummary& s, const dem::WaveProfiles& p) {
    json::Value w = json::Value::object();
    w["present"] = s.present;
    w["speed"] = s.speed;
    w["amplitude"] = s.amplitude;
    w["phi_plateau"] = s.phi_plateau;
    w["phi_min"] = s.phi_min;
    w["plug_fraction"] = s.plug_fraction;
    w["waves_in_box"] = s.waves_in_box;
    w["wavelength"] = s.wavelength;
    w["mode_spectrum"] = json::Value(s.mode_spectrum);
    w["mode_changed"] = s.mode_changed;
    w["count_disagrees"] = s.count_disagrees;
    w["snapshots_used"] = static_cast<long long>(s.snapshots_used);
    w["realizations_used"] = s.realizations_used;
    w["realizations_excluded"] = s.realizations_excluded;
    // Each realization's dominant mode per averaging window, the mode of what it offered, and
    // whether it was averaged (dem/wave.hpp WaveSummary::per_realization).
    json::Value per = json::Value::array();
    for (const auto& r : s.per_realization) {
        json::Value o = json::Value::object();
        o["mode"] = r.mode;
        o["used"] = r.used;
        o["snapshots"] = static_cast<long long>(r.snapshots);
        o["window_t_begin"] = json::Value(r.window_t_begin);
        o["window_t_end"] = json::Value(r.window_t_end);
        o["window_modes"] = json::Value(r.window_modes);
        per.push_back(std::move(o));
    }
    w["per_realization"] = std::move(per);
    // Branch census: how much of the profile is compaction / dilation, and the largest
    // dimensionless rate on each (the paper's Fig. dudz: O(1), not small).
    int nc = 0, nd = 0;
    double rc = 0, rd = 0;
    for (std::size_t i = 0; i < p.branch.size(); ++i) {
        const double r = i < p.dudz_over_sqrtT.mean.size() ? p.dudz_over_sqrtT.mean[i] : 0.0;
        if (p.branch[i] < 0) {
            ++nc;
            rc = std::max(rc, std::abs(r));
        } else if (p.branch[i] > 0) {
            ++nd;
            rd = std::max(rd, std::abs(r));
        }
    }
    w["branches"]["compaction_points"] = nc;
    w["branches"]["dilation_points"] = nd;
    w["branches"]["max_abs_rate_compaction"] = rc;
    w["branches"]["max_abs_rate_dilation"] = rd;
    return w;
}

// {value, sem, sem_between, relative sem} of one number (NaN -> null in JSON).
json::Value estimate(double value, double sem, double sem_between) {
    json::Value e = json::Value::object();
    e["value"] = value;
    e["sem"] = sem;
    e["sem_between_realizations"] = sem_between;
    e["relative_sem"] = value != 0.0 ? sem / std::abs(value) : std::nan("");
    return e;
}

// The superficial velocity's mean over the averaging windows and its standard error: the
// windowed tau_int of each realization's series, the realizations as independent.
struct SeriesEstimate {
    double mean = 0.0, sem = 0.0;
};
SeriesEstimate average_series(const std::vector<dem::DemRunResult>& runs,
                              std::vector<double> dem::DemTimeSeries::*series) {
    SeriesEstimate out;
    double var = 0.0;
    const auto R = static_cast<double>(runs.size());
    for (const auto& run : runs) {
        std::vector<double> x;
        for (std::size_t i = 0; i < run.timeseries.t.size(); ++i)
            if (run.timeseries.t[i] > run.t_spinup_used + 1e-9)
                x.push_back((run.timeseries.*series)[i]);
        const stats::SeriesError e = stats::series_error(x);
        out.mean += e.mean / R;
        var += e.sem * e.sem / (R * R);
    }
    out.sem = std::sqrt(var);
    return out;
}

// The wave's headline numbers with their errors (summary.json "dem.estimates").
json::Value wave_estimates(const dem::WaveResult& w) {
    json::Value e = json::Value::object();
    for (const auto& n : dem::kWaveNumbers)
        e[n.name] = estimate(w.summary.*n.value, w.errors.sem.*n.sem, w.errors.between.*n.sem);
    return e;
}

// Do the realizations agree within their own errors (summary "dem.realization_consistency")?
// Per number stats::consistency over the realizations' own values and errors, flagged at p <
// stats::kConsistencyP; `sem_scaled` (in dem.estimates) is, for a flagged number, the error
// that the spread between the realizations supports, the Birge ratio times the error the
// realizations' own errors give their mean (stats::Consistency::scaled_sem), and never below
// the sem; the sem itself otherwise.
json::Value realization_consistency(const dem::WaveErrorInfo& e, json::Value& estimates) {
    json::Value o = json::Value::object();
    const std::size_t R = e.realization_values.size();
    o["realizations_tested"] = static_cast<long long>(R);  // 0 below 2: nothing to test
    o["method"] =
        "chi2 = Sum ((x_r - xbar)/sem_r)^2 over the realizations' own values, R - 1 dof; the "
        "speed's sem_r from its own phase increments, the others' the within-realization sem "
        "of a stratified block bootstrap times sqrt(N / n_r) (core/statistics.hpp "
        "consistency, dem/wave_average.cpp realization_errors)";
    o["threshold_p"] = stats::kConsistencyP;
    bool all = true;
    json::Value bad = json::Value::array();
    for (const auto& n : dem::kWaveNumbers) {
        std::vector<double> x, s;
        for (std::size_t r = 0; r < R; ++r) {
            x.push_back(e.realization_values[r].*n.value);
            s.push_back(e.realization_sem[r].*n.sem);
        }
        const stats::Consistency c = stats::consistency(x, s);
        json::Value& v = o["numbers"][n.name];
        v["values"] = json::Value(x);
        v["sems"] = json::Value(s);
        v["chi2"] = c.chi2;
        v["dof"] = c.dof;
        v["p_value"] = c.p_value;
        v["birge_ratio"] = c.birge_ratio;
        const bool ok = !(c.p_value < stats::kConsistencyP);  // NaN (R < 2): nothing to test
        v["consistent"] = ok;
        if (!ok) {
            all = false;
            bad.push_back(n.name);
        }
        const double sem = e.sem.*n.sem;
        // Grown only where flagged: with R = 2 the Birge ratio of agreeing realizations is
        // above 1 a third of the time by chance, and would inflate errors that are right.
        // (Session 13 scaled the pooled sem instead. The pooled bootstrap resamples blocks across
        // the realizations and so already holds part of their spread, which the Birge ratio
        // then counted again: 0.0075 against this 0.0049 on the amps L_z 4.5 amplitude.)
        estimates[n.name]["sem_scaled"] = ok ? sem : std::max(sem, c.scaled_sem);
    }
    o["consistent"] = all;
    o["inconsistent"] = std::move(bad);
    return o;
}

json::Value errors_json(const dem::WaveErrorInfo& e, double snapshot_interval) {
    json::Value o = json::Value::object();
    o["method"] =
        "block bootstrap over the snapshot series; speed from the phase increments' "
        "tau_int (core/statistics.hpp)";
    o["resamples"] = dem::kBootstrapResamples;
    o["blocks"] = e.blocks;
    o["block_snapshots"] = static_cast<long long>(e.block_snapshots);
    o["block_time"] = e.block_time;
    o["tau_int_snapshots"] = e.tau_int;
    o["tau_int_time"] = e.tau_int * snapshot_interval;
    o["tau_series"] = e.tau_series;
    o["short_blocks"] = e.short_blocks;
    o["converged"] = e.converged;
    o["variance_correction"] = e.variance_correction;
    o["lower_bound"] = !e.converged;
    return o;
}

// Time windows (dem.time_windows = K > 1; summary "dem.windows", /dem/windows): every
// realization's averaging window cut into K consecutive parts of equal length, and the wave
// numbers of each part (all realizations' k-th parts together) with their standard errors. The
// correlation is the full window's (as for the convergence parts: a part's own tau_int is
// biased low). The times are the realizations' mean of each part's start and end.
void write_windows(StageContext& ctx, json::Value& js,
                   const std::vector<const dem::WaveObserver*>& obs, const dem::WaveResult& full,
                   const std::vector<dem::DemRunResult>& runs, int windows) {
    if (windows <= 1) return;
    const auto K = static_cast<std::size_t>(windows);
    std::vector<double> t_begin(K, 0.0), t_end(K, 0.0), f_begin(K), f_end(K);
    const double R = static_cast<double>(runs.size());
    for (std::size_t k = 0; k < K; ++k) {
        f_begin[k] = static_cast<double>(k) / static_cast<double>(K);
        f_end[k] = static_cast<double>(k + 1) / static_cast<double>(K);
        for (const auto& run : runs) {
            const double t1 = run.timeseries.t.empty() ? 0.0 : run.timeseries.t.back();
            const double t0 = std::min(run.t_spinup_used, t1);
            t_begin[k] += (t0 + f_begin[k] * (t1 - t0)) / R;
            t_end[k] += (t0 + f_end[k] * (t1 - t0)) / R;
        }
    }
    std::vector<dem::WaveResult> parts;
    for (std::size_t k = 0; k < K; ++k) {
        dem::CombineOptions o;
        o.begin_fraction = f_begin[k];
        o.fraction = f_end[k];
        o.reference = &full.errors;
        parts.push_back(dem::combine_realizations(obs, o));
    }
    json::Value w = json::Value::object();
    w["count"] = windows;
    w["t_begin"] = json::Value(t_begin);
    w["t_end"] = json::Value(t_end);
    ctx.results.write("/dem/windows/t_begin", t_begin, "sqrt(d_p/g)");
    ctx.results.write("/dem/windows/t_end", t_end, "sqrt(d_p/g)");
    for (const auto& n : dem::kWaveNumbers) {
        std::vector<double> value, sem;
        for (const auto& p : parts) {
            value.push_back(p.summary.*n.value);
            sem.push_back(p.errors.sem.*n.sem);
        }
        w[n.name]["value"] = json::Value(value);
        w[n.name]["sem"] = json::Value(sem);
        ctx.results.write(std::string("/dem/windows/") + n.name + "/value", value,
                          "as the observable");
        ctx.results.write(std::string("/dem/windows/") + n.name + "/sem", sem, "as the observable");
    }
    js["windows"] = w;
}

// Error against run time (summary.json "dem.convergence", /dem/convergence): the standard
// error of each headline observable from the first 1/8, 1/4, 1/2 and all of every
// realization's averaging window, against the averaging time (summed over realizations) and
// the wall time it took (pro rata of the averaging steps), and the projection to
// dem.target_error (relative) with sem ~ 1/sqrt(t).
void write_convergence(StageContext& ctx, json::Value& js,
                       const std::vector<const dem::WaveObserver*>& obs,
                       const dem::WaveResult& full, double t_average_total,
                       double wall_average_total) {
    const double fractions[] = {0.125, 0.25, 0.5, 1.0};
    const auto& table = dem::kHeadlineNumbers;
    std::vector<dem::WaveResult> parts;
    for (double f : fractions) {
        if (f == 1.0) break;
        dem::CombineOptions o;
        o.fraction = f;
        o.reference = &full.errors;
        parts.push_back(dem::combine_realizations(obs, o));
    }
    const double target = ctx.scene.dem.target_error;
    json::Value c = json::Value::object();
    c["fractions"] = std::vector<double>(std::begin(fractions), std::end(fractions));
    std::vector<double> t_avg, wall;
    for (double f : fractions) {
        t_avg.push_back(f * t_average_total);
        wall.push_back(f * wall_average_total);
    }
    c["t_average"] = json::Value(t_avg);
    c["wall_s"] = json::Value(wall);
    c["target_error"] = target;
    double worst_wall = 0.0, worst_t = 0.0;
    for (const auto& ob : table) {
        std::vector<double> sem, val;
        for (const auto& p : parts) {
            sem.push_back(p.errors.sem.*ob.sem);
            val.push_back(p.summary.*ob.value);
        }
        sem.push_back(full.errors.sem.*ob.sem);
        val.push_back(full.summary.*ob.value);
        json::Value& o = c["observables"][ob.name];
        o["value"] = json::Value(val);
        o["sem"] = json::Value(sem);
        // Log-log slope of sem against averaging time over the four points (-1/2 expected).
        double sx = 0, sy = 0, sxx = 0, sxy = 0;
        int n = 0;
        for (std::size_t i = 0; i < sem.size(); ++i) {
            if (!(sem[i] > 0.0) || !std::isfinite(sem[i])) continue;
            const double x = std::log(t_avg[i]), y = std::log(sem[i]);
            sx += x;
            sy += y;
            sxx += x * x;
            sxy += x * y;
            ++n;
        }
        o["loglog_slope"] = n >= 3 ? (n * sxy - sx * sy) / (n * sxx - sx * sx) : std::nan("");
        // Projection from the full window: t needed = t * (sem / (target |value|))^2.
        const double goal = target * std::abs(val.back());
        const double ratio = goal > 0.0 ? sem.back() / goal : std::nan("");
        const double t_need = t_average_total * ratio * ratio;
        const double w_need = wall_average_total * ratio * ratio;
        o["target_sem"] = goal;
        o["projected_t_average"] = t_need;
        o["projected_wall_s"] = w_need;
        o["target_met"] = std::isfinite(ratio) && ratio <= 1.0;
        if (std::isfinite(w_need)) {
            worst_wall = std::max(worst_wall, w_need);
            worst_t = std::max(worst_t, t_need);
        }
        ctx.results.write(std::string("/dem/convergence/") + ob.name + "/sem", sem,
                          "as the observable");
        ctx.results.write(std::string("/dem/convergence/") + ob.name + "/value", val,
                          "as the observable");
    }
    c["projected_t_average"] = worst_t;
    c["projected_wall_s"] = worst_wall;
    // Stationarity: the second half of the window against the first, z = (b - a)/sqrt(sa^2 +
    // sb^2). A wave still growing or coarsening shows |z| > 3: its window mean then depends on
    // the window, whatever its standard error says.
    // The first half is parts[2] (fraction 1/2, the same reference).
    dem::CombineOptions second;
    second.begin_fraction = 0.5;
    second.reference = &full.errors;
    const dem::WaveResult& a = parts[2];
    const dem::WaveResult b = dem::combine_realizations(obs, second);
    bool stationary = true;
    json::Value st = json::Value::object();
    for (const auto& ob : table) {
        const double va = a.summary.*ob.value, vb = b.summary.*ob.value;
        const double sa = a.errors.sem.*ob.sem, sb = b.errors.sem.*ob.sem;
        const double z = (vb - va) / std::sqrt(sa * sa + sb * sb);
        json::Value& o = st[ob.name];
        o["first_half"] = va;
        o["second_half"] = vb;
        o["z"] = z;
        if (std::isfinite(z) && std::abs(z) > 3.0) stationary = false;
    }
    st["stationary"] = stationary;
    js["stationarity"] = st;
    ctx.results.write("/dem/convergence/t_average", t_avg,
                      "sqrt(d_p/g) (summed over realizations)");
    ctx.results.write("/dem/convergence/wall_s", wall, "s (pro rata of the averaging steps)");
    js["convergence"] = c;
}

// The sink the driver sees: the wave observers, plus particle dumps (HDF5 + XDMF) every
// dem.particle_snapshot_interval when asked for. Checkpoints carry both states.
class RunSink : public dem::SnapshotSink {
  public:
    RunSink(dem::WaveObserver& obs, const Scene& s, const std::string& stem, bool resume)
        : obs_(obs), interval_(s.dem.particle_snapshot_interval) {
        if (interval_ > 0) writer_ = std::make_unique<dem::ParticleSnapshotWriter>(stem, resume);
    }
    bool wants_pair_forces() const override { return obs_.wants_pair_forces() || writer_; }
    void on_snapshot(dem::Phase phase, double t, const dem::ParticleState& state,
                     const dem::BoxGeometry& box,
                     const std::vector<dem::PairForce>* pairs) override {
        obs_.on_snapshot(phase, t, state, box, pairs);
        if (writer_ && t + 1e-9 >= next_dump_) {
            writer_->write(t, state, box, pairs);
            next_dump_ = (std::floor(t / interval_ + 1e-9) + 1.0) * interval_;
        }
    }
    int samples_per_snapshot() const override { return obs_.samples_per_snapshot(); }
    void on_sample(double t, const dem::ParticleState& state, const dem::BoxGeometry& box,
                   const std::vector<dem::PairForce>* pairs) override {
        obs_.on_sample(t, state, box, pairs);
    }
    bool spinup_complete(double t) override { return obs_.spinup_complete(t); }
    bool averaging_complete(double t) override { return obs_.averaging_complete(t); }
    std::vector<std::uint8_t> save_state() const override {
        std::vector<std::uint8_t> a = obs_.save_state();
        std::vector<std::uint8_t> b = writer_ ? writer_->save_state() : std::vector<std::uint8_t>{};
        const std::uint64_t na = a.size();
        const std::size_t head = sizeof na + sizeof next_dump_;
        std::vector<std::uint8_t> out(head + a.size() + b.size());
        std::memcpy(out.data(), &na, sizeof na);
        std::memcpy(out.data() + sizeof na, &next_dump_, sizeof next_dump_);
        if (!a.empty()) std::memcpy(out.data() + head, a.data(), a.size());
        if (!b.empty()) std::memcpy(out.data() + head + a.size(), b.data(), b.size());
        return out;
    }
    void restore_state(const std::vector<std::uint8_t>& bytes) override {
        std::uint64_t na = 0;
        if (bytes.size() < sizeof na + sizeof next_dump_)
            throw RunError("checkpoint: sink state truncated");
        std::memcpy(&na, bytes.data(), sizeof na);
        std::memcpy(&next_dump_, bytes.data() + sizeof na, sizeof next_dump_);
        const std::size_t off = sizeof na + sizeof next_dump_;
        if (bytes.size() < off + na) throw RunError("checkpoint: sink state truncated");
        obs_.restore_state({bytes.begin() + static_cast<std::ptrdiff_t>(off),
                            bytes.begin() + static_cast<std::ptrdiff_t>(off + na)});
        if (writer_) {
            writer_->restore_state(
                {bytes.begin() + static_cast<std::ptrdiff_t>(off + na), bytes.end()});
        }
    }

  private:
    dem::WaveObserver& obs_;
    double interval_;
    double next_dump_ = 0.0;
    std::unique_ptr<dem::ParticleSnapshotWriter> writer_;
};

}  // namespace

RealizationOutcome run_realization(const Scene& scene, int r,
                                   const std::filesystem::path& point_out, const RunOptions& opt) {
    RealizationOutcome o;
    o.index = r;
    try {
        o.observer = std::make_shared<dem::WaveObserver>(scene, r);
        dem::DemRunIo io;
        io.output_dir = realization_dir(point_out, scene.dem.realizations, r).string();
        std::filesystem::create_directories(io.output_dir);
        // A sweep or ensemble resumed with --resume continues every realization that has a
        // checkpoint and starts the others (interrupted before they began) from scratch.
        io.resume = opt.resume && std::filesystem::exists(io.output_dir + "/checkpoint.bin");
        // (Under mpiexec a LAMMPS run's ranks > 0 have none of their own: rank 0's is read and
        // broadcast by the DEM driver, dem/run.cpp.)
        const bool shares_rank0s = scene.dem.backend == "lammps" && mpi_world().rank > 0;
        if (opt.resume && !io.resume && !shares_rank0s) {
            std::fprintf(stderr, "bedwave: no checkpoint in %s: realization %d starts from t = 0\n",
                         io.output_dir.c_str(), r);
        }
        io.realization = r;
        io.quiet = opt.quiet;
        RunSink sink(*o.observer, scene, io.output_dir + "/particles", io.resume);
        o.run = run_dem_backend(scene, io, &sink);  // dem.backend: native or LAMMPS
    } catch (const InputError& e) {
        o.error = e.what();
        o.input_error = true;
    } catch (const std::exception& e) {
        o.error = e.what();
    }
    return o;
}

void stage_dem(StageContext& ctx) {
    const Scene& scene = ctx.scene;
    const int R = scene.dem.realizations;
    json::Value& js = ctx.summary["dem"];
    // Serial, over MPI ranks or local workers (ctx.opt.realizations); in index order, each
    // with its observer restored, so everything below is the serial path's.
    std::vector<RealizationOutcome> outcomes = run_realizations(scene, ctx.out, ctx.opt);
    std::vector<const dem::WaveObserver*> obs;
    std::vector<dem::DemRunResult> runs;
    for (auto& o : outcomes) {
        const int r = o.index;
        if (!o.error.empty()) {
            if (o.input_error) throw InputError(o.error);
            throw RunError(R == 1 ? o.error
                                  : "DEM realization " + std::to_string(r) + ": " + o.error);
        }
        runs.push_back(std::move(o.run));
        const auto& run = runs.back();
        const std::string g =
            R == 1 ? "/dem/timeseries" : "/dem/realizations/" + std::to_string(r) + "/timeseries";
        write_timeseries(ctx.results, g, run.timeseries);
        if (R > 1 && r == 0) write_timeseries(ctx.results, "/dem/timeseries", run.timeseries);
        ctx.results.flush();
        if (!run.completed) {
            js["completed"] = false;
            js["stop_reason"] = run.stop_reason;
            throw RunError(
                "DEM realization " + std::to_string(r) + " stopped at t = " +
                std::to_string(run.timeseries.t.empty() ? 0.0 : run.timeseries.t.back()) + ": " +
                run.stop_reason +
                (run.checkpoint_written
                     ? " (checkpoint kept in " + realization_dir(ctx.out, R, r).string() +
                           "; continue with --resume)"
                     : ""));
        }
        obs.push_back(o.observer.get());
    }
    if (static_cast<int>(obs.size()) != R) {
        throw RunError("DEM: " + std::to_string(obs.size()) + " of " + std::to_string(R) +
                       " realizations came back");
    }
    const dem::WaveResult wave = dem::combine_realizations(obs);
    write_wave(ctx.results, wave);
    ctx.results.flush();

    // Sums over realizations: steps and wall time add, the rates are pooled.
    long long steps = 0;
    double wall = 0, observer_wall = 0, usup = 0, usup_grid = 0, bT = 0, bp = 0, tspin = 0;
    bool spin_ok = true;
    for (const auto& run : runs) {
        steps += run.steps;
        wall += run.wall_s;
        observer_wall += run.observer_wall_s;
        usup += run.superficial_velocity / R;
        usup_grid += run.superficial_velocity_grid / R;
        bT += run.box_average.temperature / R;
        bp += run.box_average.pressure / R;
        tspin = std::max(tspin, run.t_spinup_used);
        spin_ok = spin_ok && run.spinup_converged;
    }
    const auto& r0 = runs.front();
    js["particles"] = r0.particles;
    js["steps"] = steps;
    js["dt"] = r0.dt;
    js["t_collision"] = r0.t_collision;
    // The gas coupling interval (dem.coupling_steps; 1: the gas every step, the paper's) and
    // the time between two gas passes it gives.
    js["coupling_steps"] = scene.dem.coupling_steps;
    js["gas_dt"] = r0.dt * static_cast<double>(scene.dem.coupling_steps);
    js["wall_s"] = wall;
    js["observer_wall_s"] = observer_wall;
    js["particle_steps_per_s"] =
        wall > 0 ? static_cast<double>(r0.particles) * static_cast<double>(steps) / wall : 0.0;
    // In the loop: the stepping alone (no observers, output or set-up) of this invocation,
    // the mean over the realizations of each one's rate (bench/run_bench.sh, issue 17).
    double loop_rate = 0.0;
    for (const auto& run : runs) loop_rate += run.particle_steps_per_s / static_cast<double>(R);
    js["particle_steps_per_s_loop"] = loop_rate;
    js["superficial_velocity"] = usup;
    js["superficial_velocity_grid"] = usup_grid;
    js["superficial_velocity_uniform"] = scene.derived.superficial_velocity_uniform;
    js["box_average"]["phi"] = r0.box_average.phi;
    js["box_average"]["temperature"] = bT;
    js["box_average"]["pressure"] = bp;
    js["wave"] = wave_json(wave.summary, wave.profiles);
    // Did it travel (dem/wave.hpp wave_travel)? A pattern that stood still is a bed at rest.
    const dem::WaveTravel travel = dem::wave_travel(wave);
    js["wave"]["travelling"] = travel.travelling;
    js["wave"]["travelled_wavelengths"] = travel.wavelengths;
    js["wave"]["travelled_wavelengths_sem"] = travel.wavelengths_sem;
    js["wave"]["travel_duration"] = travel.duration;
    // A realization left out of the average (it ran into another number of waves) is a state
    // of its own: its own wave numbers, each with its block-bootstrap sem, beside its modes
    // (the amps set's 12 box at phi_avg 0.56 held two waves of 6 in one realization and one
    // of 12 in the other).
    json::Value& per = js["wave"]["per_realization"];
    for (std::size_t r = 0; r < wave.summary.per_realization.size() && r < obs.size(); ++r) {
        if (wave.summary.per_realization[r].used || r >= per.size()) continue;
        const dem::WaveResult own = dem::combine_realizations({obs[r]});
        json::Value alone = wave_estimates(own);
        alone["waves_in_box"] = own.summary.waves_in_box;
        alone["wavelength"] = own.summary.wavelength;
        alone["present"] = own.summary.present;
        alone["travelling"] = dem::wave_travel(own).travelling;
        per[r]["alone"] = std::move(alone);
    }
    // Standard errors (issue 13): the wave's numbers by the block bootstrap, U_s by the
    // windowed tau_int of its series; "lower_bound" when the window is short for its
    // correlation time.
    json::Value est = wave_estimates(wave);
    const SeriesEstimate us = average_series(runs, &dem::DemTimeSeries::superficial_velocity);
    js["realization_consistency"] = realization_consistency(wave.errors, est);
    est["superficial_velocity"] = estimate(us.mean, us.sem, std::nan(""));
    js["estimates"] = est;
    js["errors"] = errors_json(wave.errors, scene.dem.snapshot_interval);
    double t_avg_total = 0.0, wall_avg_total = 0.0;
    for (const auto& run : runs) {
        const double t_end = run.timeseries.t.empty() ? 0.0 : run.timeseries.t.back();
        const double t_avg = std::max(0.0, t_end - run.t_spinup_used);
        t_avg_total += t_avg;
        wall_avg_total += t_end > 0.0 ? run.wall_s * t_avg / t_end : 0.0;
    }
    write_convergence(ctx, js, obs, wave, t_avg_total, wall_avg_total);
    write_windows(ctx, js, obs, wave, runs, scene.dem.time_windows);
    if (scene.dem.t_average_auto) {
        // dem.t_average = "auto": how long each realization averaged, and whether it got there.
        bool all = true;
        double longest = 0.0;
        for (const auto& run : runs) {
            all = all && run.target_reached;
            longest = std::max(longest, run.t_average_used);
        }
        json::Value& a = js["t_average_auto"];
        a["target_error"] = scene.dem.target_error;
        a["t_average_min"] = scene.dem.t_average_min;
        a["t_average_max"] = scene.dem.t_average_max;
        a["t_average_used"] = longest;
        a["target_reached"] = all;
        a["stopped_at_max"] = !all;
        if (!all && !ctx.opt.quiet)
            std::fprintf(stderr,
                         "bedwave: dem.t_average = auto stopped at dem.t_average_max = %s "
                         "before every realization reached dem.target_error = %s\n",
                         shortest(scene.dem.t_average_max).c_str(),
                         shortest(scene.dem.target_error).c_str());
    }
    js["realizations"] = R;
    if (!ctx.opt.realizations_choice.empty()) {
        js["realizations_choice"]["mode"] = "auto";
        js["realizations_choice"]["realizations"] = R;
        js["realizations_choice"]["cores"] = ctx.opt.realizations_cores;
        js["realizations_choice"]["reason"] = ctx.opt.realizations_choice;
        // How many of this run's realizations stepped at once: --jobs workers, MPI ranks, or
        // one after the other (also inside a sweep point, whose points may run side by side).
        int at_once = 1;
        if (ctx.opt.realizations == Distribution::Jobs) at_once = std::min(ctx.opt.jobs, R);
        if (ctx.opt.realizations == Distribution::Mpi) at_once = std::min(mpi_world().size, R);
        js["realizations_choice"]["at_once"] = std::max(1, at_once);
    } else if (ctx.earlier_realizations_choice.is_object()) {
        js["realizations_choice"] = ctx.earlier_realizations_choice;
    }
    js["t_spinup_used"] = tspin;
    js["spinup_converged"] = spin_ok;
    js["completed"] = true;
}

}  // namespace bedwave::pipeline
