// The "tfm" stage: time integration of the two-fluid model from the uniform state plus a
// disturbance (or from a DEM profile), snapshots, solver statistics and the final wave.
//
// Initial state: phi_avg, v = 0, T0 and j0 of uniform_state() (continuum/uniform.hpp), plus
//  - tfm.perturbation eps > 0: phi = phi_avg (1 + eps [cos(2 pi z/L) + 0.1 r(z)]), r uniform in
//    [-1, 1] from tfm.seed (the box mode plus small noise, so that the box's own selection of
//    modes is visible), then the mean is restored to phi_avg exactly;
//  - or tfm.initial_profile = results.h5 with /dem/profiles/z and /dem/profiles/phi: the
//    profile is taken as one period, mapped onto [0, L), linearly interpolated (periodic) onto
//    the cell centres and rescaled (multiplied) so that its mean is phi_avg.
//
// Final wave (last 20 % of the snapshots, at least 3): dominant mode n* = argmax |c_n| of the
// last snapshot, c_n = Sum phi_i exp(-2 pi i n z_i/L) dz; speed c = -(L/(2 pi n*)) d arg c_n*/dt
// (least squares on the unwrapped phase; positive = rising, lab frame); amplitude max - min
// of the last phi profile; plateau = mean phi where phi >= max - 0.01; phi_min. The wave is
// "present" when the amplitude exceeds max(0.01, 10 x the initial amplitude) (grown by an
// order of magnitude) or when it persists: amplitude >= 0.01 and at least 95 % of its value at
// the start of the last 20 % (a finite-amplitude wave from a large disturbance that does not
// decay; a decaying disturbance fails both). speed_resolved flags phase aliasing.
#pragma once

#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "continuum/integrator.hpp"
#include "continuum/model.hpp"
#include "core/errors.hpp"
#include "core/json.hpp"

namespace bedwave {
struct Scene;
class H5Out;
}  // namespace bedwave

namespace bedwave::continuum {

struct TfmRunOptions {
    bool quiet = false;            // no progress on stderr
    bool throw_on_failure = true;  // throw TfmRunError (holding the partial result)
};

struct TfmSnapshot {
    double t = 0.0, j = 0.0;
    std::vector<double> phi, v, T;  // cell-centre profiles (T = T_iso for isothermal)
    double mass = 0.0;              // Int phi dz
    double momentum = 0.0;          // Int phi v dz
};

struct WaveSummary {
    bool present = false;
    double speed = 0.0;      // lab frame, positive = rising
    double amplitude = 0.0;  // max phi - min phi
    double phi_plateau = 0.0;
    double phi_min = 0.0;
    double wavelength = 0.0;     // L / n*
    int mode = 0;                // n*
    double threshold = 0.0;      // amplitude that counts as grown ("present")
    bool persisting = false;     // amplitude >= 0.01 and not decaying over the last 20 %
    bool speed_resolved = true;  // false: phase moved > 0.8 pi per output interval (aliasing:
                                 // the speed is unreliable; lower tfm.output_interval)
};

struct TfmRunResult {
    TfmParams params;
    int cells = 0;
    std::string integrator;
    std::vector<double> z;      // cell centres
    double j0 = 0.0, T0 = 0.0;  // uniform state
    double initial_amplitude = 0.0;
    std::vector<TfmSnapshot> snapshots;
    SolverStats stats;
    double wall_s = 0.0;
    bool completed = false;
    double t_reached = 0.0;
    std::string failure;  // cause when !completed
    WaveSummary wave;
};

// A failed run (solver failure, phi reaching phi_max, ...): the message says when and why;
// partial() holds everything up to the failure (snapshots, stats) so the caller can still
// write it out.
class TfmRunError : public RunError {
  public:
    TfmRunError(const std::string& msg, std::shared_ptr<const TfmRunResult> partial)
        : RunError(msg), partial_(std::move(partial)) {}
    const TfmRunResult& partial() const { return *partial_; }

  private:
    std::shared_ptr<const TfmRunResult> partial_;
};

// The stage. Throws InputError for a bad scene (naming the key), TfmRunError for a failed run
// when opt.throw_on_failure (else returns with completed = false and failure set).
TfmRunResult run_tfm(const Scene& scene, const TfmRunOptions& opt = {});

// Same with an explicit initial state (u0 in FiniteVolume1D layout) and integrator options.
TfmRunResult run_tfm(const FiniteVolume1D& fv, const std::vector<double>& u0,
                     const std::string& integrator, const IntegratorOptions& iopt,
                     const TfmRunOptions& opt = {});

// The initial state of run_tfm(scene) (exposed for tests and for the convergence study).
std::vector<double> initial_state(const Scene& scene, const FiniteVolume1D& fv);

// c_n = Sum_i phi_i exp(-2 pi i n z_i / L) dz.
std::complex<double> fourier_coefficient(const std::vector<double>& phi, double length, int n);

// The final-wave analysis described above, on any snapshot series.
WaveSummary analyse_wave(const std::vector<TfmSnapshot>& snaps, double length,
                         double initial_amplitude);

// results.h5: /tfm/z (cells), /tfm/t, /tfm/j, /tfm/mass, /tfm/momentum (snapshots),
// /tfm/phi, /tfm/v, /tfm/T (snapshots x cells), /tfm/wave/* and /tfm/solver/* scalars; the
// group carries the attributes integrator, model, completed, failure.
void write_tfm_results(H5Out& out, const TfmRunResult& r);

// The summary.json "tfm" object without "stability" (the stability stage adds it):
// {"wall_s", "uniform": {"superficial_velocity", "temperature"}, "wave": {...},
//  "solver": {"integrator", "steps", ...}, "completed", "t_reached", "failure",
//  "gas_production", "model", "cells"}.
json::Value tfm_summary(const TfmRunResult& r);

}  // namespace bedwave::continuum
