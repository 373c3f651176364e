// Stage "dem": runs dem.realizations independent DEM realizations with the wave observers,
// pools them in the co-travelling frame and writes /dem/... to results.h5 and "dem" to
// summary.json (SPEC section 6).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

#include "app/dem_backend.hpp"
#include "app/stage_impl.hpp"
#include "app/sweep_realizations.hpp"
#include "core/errors.hpp"
#include "dem/observers.hpp"
#include "dem/run.hpp"
#include "dem/snapshots.hpp"

namespace bedwave::app {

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
    w["waves_in_box"] = s.waves_in_box;
    w["wavelength"] = s.wavelength;
    w["mode_spectrum"] = json::Value(s.mode_spectrum);
    w["mode_changed"] = s.mode_changed;
    w["count_disagrees"] = s.count_disagrees;
    w["snapshots_used"] = static_cast<long long>(s.snapshots_used);
    w["realizations_used"] = s.realizations_used;
    w["realizations_excluded"] = s.realizations_excluded;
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
                     const dem::BoxGeometry& box, const std::vector<dem::PairForce>* pairs) override {
        obs_.on_snapshot(phase, t, state, box, pairs);
        if (writer_ && t + 1e-9 >= next_dump_) {
            writer_->write(t, state, box, pairs);
            next_dump_ = (std::floor(t / interval_ + 1e-9) + 1.0) * interval_;
        }
    }
    bool spinup_complete(double t) override { return obs_.spinup_complete(t); }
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
        if (bytes.size() < sizeof na + sizeof next_dump_) throw RunError("checkpoint: sink state truncated");
        std::memcpy(&na, bytes.data(), sizeof na);
        std::memcpy(&next_dump_, bytes.data() + sizeof na, sizeof next_dump_);
        const std::size_t off = sizeof na + sizeof next_dump_;
        if (bytes.size() < off + na) throw RunError("checkpoint: sink state truncated");
        obs_.restore_state({bytes.begin() + static_cast<std::ptrdiff_t>(off),
                            bytes.begin() + static_cast<std::ptrdiff_t>(off + na)});
        if (writer_) {
            writer_->restore_state({bytes.begin() + static_cast<std::ptrdiff_t>(off + na), bytes.end()});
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
        if (opt.resume && !io.resume) {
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
        const std::string g = R == 1 ? "/dem/timeseries"
                                     : "/dem/realizations/" + std::to_string(r) + "/timeseries";
        write_timeseries(ctx.results, g, run.timeseries);
        if (R > 1 && r == 0) write_timeseries(ctx.results, "/dem/timeseries", run.timeseries);
        ctx.results.flush();
        if (!run.completed) {
            js["completed"] = false;
            js["stop_reason"] = run.stop_reason;
            throw RunError("DEM realization " + std::to_string(r) + " stopped at t = " +
                           std::to_string(run.timeseries.t.empty() ? 0.0 : run.timeseries.t.back()) +
                           ": " + run.stop_reason + " (checkpoint kept in " +
                           realization_dir(ctx.out, R, r).string() + "; continue with --resume)");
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
    double wall = 0, usup = 0, usup_grid = 0, bT = 0, bp = 0, tspin = 0;
    bool spin_ok = true;
    for (const auto& run : runs) {
        steps += run.steps;
        wall += run.wall_s;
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
    js["wall_s"] = wall;
    js["particle_steps_per_s"] =
        wall > 0 ? static_cast<double>(r0.particles) * static_cast<double>(steps) / wall : 0.0;
    js["superficial_velocity"] = usup;
    js["superficial_velocity_grid"] = usup_grid;
    js["superficial_velocity_uniform"] = scene.derived.superficial_velocity_uniform;
    js["box_average"]["phi"] = r0.box_average.phi;
    js["box_average"]["temperature"] = bT;
    js["box_average"]["pressure"] = bp;
    js["wave"] = wave_json(wave.summary, wave.profiles);
    js["realizations"] = R;
    js["t_spinup_used"] = tspin;
    js["spinup_converged"] = spin_ok;
    js["completed"] = true;
}

}  // namespace bedwave::app
