// The DEM observers (SPEC 2.5-2.6): a SnapshotSink that coarse-grains every snapshot
// (dem/coarse.hpp), feeds the wave frame (dem/wave.hpp) and decides the automatic spin-up.
// Output writing is the caller's: result() returns plain structs (WaveProfiles, WaveSummary,
// the phase series) for results.h5 and summary.json.
//
// Usage by the run driver, per realization r:
//     WaveObserver obs(scene, r);
//     ... driver calls obs.on_snapshot(...) every dem.snapshot_interval ...
//     WaveResult res = combine_realizations({&obs0, &obs1, ...});   // or obs.result()
#pragma once

#include <cstdint>
#include <vector>

#include "core/scene.hpp"
#include "dem/coarse.hpp"
#include "dem/snapshot_sink.hpp"
#include "dem/wave.hpp"

namespace bedwave::dem {

class WaveObserver : public SnapshotSink {
  public:
    // Settings from scene.coarse, scene.box and scene.dem.snapshot_interval. Throws InputError
    // for bad coarse.* keys.
    explicit WaveObserver(const Scene& scene, int realization = 0);
    // Same with explicit wave options (tests: shorter windows).
    WaveObserver(const Scene& scene, int realization, const WaveOptions& options);

    bool wants_pair_forces() const override { return grainer_.needs_pair_forces(); }
    void on_snapshot(Phase phase, double t, const ParticleState& state, const BoxGeometry& box,
                     const std::vector<PairForce>* pairs) override;
    int samples_per_snapshot() const override { return samples_; }
    void on_sample(double t, const ParticleState& state, const BoxGeometry& box,
                   const std::vector<PairForce>* pairs) override;
    bool spinup_complete(double t) override;
    // dem.t_average = "auto": the relative standard error of speed, amplitude and plateau of
    // this realization alone is at most dem.target_error * sqrt(dem.realizations) (R pooled
    // realizations then reach the target together), with a wave present, at least
    // kMinResampleBlocks blocks, and every headline series long enough for its tau_int; the
    // speed of a pattern that does not travel is not held to it (dem::averaging_target_met).
    bool averaging_complete(double t) override;
    std::vector<std::uint8_t> save_state() const override;
    void restore_state(const std::vector<std::uint8_t>& bytes) override;

    // Averages of this realization alone.
    WaveResult result() const { return analyzer_.result(); }
    int realization() const { return realization_; }
    const CoarseGrainer& grainer() const { return grainer_; }
    const WaveAnalyzer& analyzer() const { return analyzer_; }
    // The last snapshot's coarse profile (e.g. for a live plot or the box time series).
    const CoarseProfile& last_profile() const { return last_; }

  private:
    int realization_;
    int samples_ = 1;
    double target_ = 0.01;
    CoarseGrainer grainer_;
    WaveAnalyzer analyzer_;
    CoarseProfile last_;
};

// Pools realizations: mean and std over all snapshots of all realizations, each folded with
// its own phase; realizations with a different dominant mode are excluded (and counted).
WaveResult combine_realizations(const std::vector<const WaveObserver*>& observers,
                                const CombineOptions& options = {});

// Wave options for a scene (window 50, tolerance 5 %, 3 windows; SPEC 2.6).
WaveOptions wave_options_for(const Scene& scene);
BoxGeometry box_geometry_for(const Scene& scene);

}  // namespace bedwave::dem
