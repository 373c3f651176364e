// The travelling-wave frame and the ensemble averages in it (SPEC 2.6).
//
// Dominant mode. c_n = (1/M) Sum_k phi(z_k) exp(-2 pi i n z_k/Lz) on the M-point coarse grid
// (the SPEC's sum divided by M, so |c_n| is the half-amplitude of mode n, independent of the
// grid). k* = argmax_{n>=1} of the time-averaged |c_n|, confirmed by counting voids: regions of
// a snapshot profile that dip below mean - (max - min)/4, i.e. the mean minus half the
// semi-amplitude (entered there, left above the mean, a hysteresis so noise cannot split a
// void). A sharp void has strong harmonics, so where the
// most frequent count (>= 1) differs from the Fourier argmax the count is trusted and
// count_disagrees is set.
//
// Phase and fold. theta = arg c_k* (a wave at z_w has theta = -2 pi z_w/lambda), lambda =
// Lz/k*; a snapshot's fields are shifted by z_w = -theta lambda/(2 pi) and the k* copies in the
// box averaged onto one wavelength (periodic linear interpolation on the fine grid, spacing
// dz/subgrid). xi = 0 is the crest of the fundamental (the plug), the void sits near lambda/2.
// Speed c = -(lambda/2 pi) d theta/dt, least squares on the unwrapped phase (positive =
// rising). Gravity is -z in the DEM and a rising wave travels to +xi, so the profile needs no
// flip.
//
// Windows. The snapshots are split into windows of `window` time units. In the averaging
// window a change of the dominant mode between windows (coarsening) sets mode_changed, and only
// the trailing run of windows with the final mode is averaged (it is not averaged across).
// Spin-up "auto": the spin-up ends when the mode and its window-mean |c_k*| change by less than
// `tolerance` (relative) between consecutive windows `stable_windows` times in a row.
//
// Statistics. Mean and (n-1) standard deviation over snapshots, per point of the folded
// profile; undefined values (NaN: no particle under the hat) are skipped. Several realizations
// pool all their snapshots (each folded with its own phase); realizations whose dominant mode
// differs from the majority are excluded and counted. The RDF mean is the ratio of the pooled
// shell counts to the pooled normalisation (less biased than a mean of noisy ratios).
// Standard errors: the block bootstrap over the snapshot series (WaveErrorInfo); the std is the
// spread of the snapshots, never an error bar.
#pragma once

#include <complex>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/wave_shape.hpp"
#include "dem/coarse.hpp"
#include "dem/snapshot_sink.hpp"

namespace bedwave::dem {

struct WaveOptions {
    double window = 50.0;            // time units per mode window (SPEC: 50)
    double snapshot_interval = 0.5;  // dem.snapshot_interval (to size the windows)
    double tolerance = 0.05;         // relative change of mean |c_k*| for "stationary"
    int stable_windows = 3;          // consecutive stationary comparisons to end spin-up
    int max_mode = 0;                // spectrum n = 1..max_mode; 0 = all modes with lambda > dz
    RdfParams rdf;                   // shell geometry of the grainer's RDF (for the means)
    int snapshots_per_window() const;
};

// c_n for n = 1..nmax of a periodic profile sampled at z_k = k Lz/M.
std::vector<std::complex<double>> mode_coefficients(std::span<const double> phi, int nmax);
std::complex<double> mode_coefficient(std::span<const double> phi, int n);
// Number of voids of one profile (see the file comment); 0 for a flat profile.
int count_voids(std::span<const double> phi);

// The mode decision of one window of snapshots.
struct ModeWindow {
    double t_begin = 0.0, t_end = 0.0;
    int fourier_mode = 0;    // argmax of the window-mean |c_n|
    int void_count = 0;      // most frequent per-snapshot count (0: no voids seen)
    int mode = 0;            // the decision: void_count if >= 1, else fourier_mode
    double amplitude = 0.0;  // window-mean |c_mode|
    bool count_disagrees = false;
};

// Per point of a profile: mean over the snapshots, the snapshot-to-snapshot standard deviation
// (a spread, not an error bar), and the standard error of the mean by the block bootstrap over
// the snapshot series (WaveErrorInfo; NaN when the run has too few snapshots for blocks).
struct FieldStats {
    std::vector<double> mean, std, sem;
    bool empty() const { return mean.empty(); }
};

// Averaged profiles in the co-travelling frame, on one wavelength. Empty vectors for fields
// whose observable was not requested. Names as in results.h5 /dem/profiles (SPEC 6).
struct WaveProfiles {
    std::vector<double> z;  // co-travelling coordinate xi in [0, lambda)
    FieldStats phi, u_x, u_y, u_z, upec_x;
    FieldStats T, T_xx, T_yy, T_zz, T_xy, T_xz, T_yz;
    FieldStats sigma_xx, sigma_yy, sigma_zz, sigma_xy, sigma_xz, sigma_yz, pressure;
    FieldStats g_contact;
    std::vector<std::vector<double>> g_shells;  // mean g_n, n = 1..shells (pooled counts)
    FieldStats dudz, dudz_over_sqrtT;           // central differences, per snapshot for std
    std::vector<int> branch;                    // -1 compaction, +1 dilation, 0 neither
    std::size_t snapshots = 0;
    // (name, stats) of every non-empty field, for output writers.
    std::vector<std::pair<std::string, const FieldStats*>> fields() const;
    std::vector<std::pair<std::string, FieldStats*>> fields();
};

struct WaveSummary {
    bool present = false;      // amplitude >= 3 z-mean(phi_std)
    double speed = 0.0;        // c, positive = rising
    double amplitude = 0.0;    // max - min of the mean phi
    double phi_plateau = 0.0;  // mean phi where phi >= max - 0.01
    double phi_min = 0.0;
    double phi_max = 0.0;
    int waves_in_box = 0;               // k*
    double wavelength = 0.0;            // Lz/k*
    std::vector<double> mode_spectrum;  // time-mean |c_n|, n = 1..nmax, over the used snapshots
    bool mode_changed = false;          // some realization changed mode during its averaging window
    bool count_disagrees = false;       // void count overruled the Fourier argmax
    std::size_t snapshots_used = 0;
    int realizations_used = 0;
    int realizations_excluded = 0;                // their dominant mode differed from the majority
    double t_used_begin = 0.0, t_used_end = 0.0;  // span of the averaged snapshots
    // What each realization showed, in order (combine_wave_results): the dominant mode of each
    // of its averaging windows, the mode of the snapshots it offered (its trailing windows
    // with its final mode), how many, and whether it was averaged (its mode is the
    // majority's). An excluded realization ran into another state: the report says which.
    struct RealizationModes {
        std::vector<double> window_t_begin, window_t_end;
        std::vector<int> window_modes;
        int mode = 0;
        std::size_t snapshots = 0;
        bool used = false;
    };
    std::vector<RealizationModes> per_realization;
    // Time means of the z-mean of the coarse-grained profiles (NaN when not requested).
    double box_phi = 0.0, box_temperature = 0.0, box_pressure = 0.0;
    // The share of the wavelength the plug fills: where the averaged co-travelling profile,
    // linear between its points, has phi > kPlugFractionPhi (core/wave_shape.hpp fraction_above;
    // issue 15 compares the one-wave states of the 18 box by it: 51 % from the plug start,
    // 35 % in a coarsened LAMMPS run).
    double plug_fraction = 0.0;
};

// Standard errors of the summary numbers (NaN where not available).
struct WaveErrors {
    double speed = std::numeric_limits<double>::quiet_NaN();
    double amplitude = std::numeric_limits<double>::quiet_NaN();
    double phi_plateau = std::numeric_limits<double>::quiet_NaN();
    double phi_min = std::numeric_limits<double>::quiet_NaN();
    double phi_max = std::numeric_limits<double>::quiet_NaN();
    double box_temperature = std::numeric_limits<double>::quiet_NaN();
    double box_pressure = std::numeric_limits<double>::quiet_NaN();
    double plug_fraction = std::numeric_limits<double>::quiet_NaN();
};

// The headline numbers of a wave, with their standard errors: what the error against run
// time, the stationarity check and dem.t_average = "auto" are about.
struct HeadlineNumber {
    const char* name;
    double WaveSummary::*value;
    double WaveErrors::*sem;
};
inline constexpr HeadlineNumber kHeadlineNumbers[] = {
    {"speed", &WaveSummary::speed, &WaveErrors::speed},
    {"amplitude", &WaveSummary::amplitude, &WaveErrors::amplitude},
    {"phi_plateau", &WaveSummary::phi_plateau, &WaveErrors::phi_plateau}};
// Every summary number that carries an error (WaveErrors), in summary.json dem.estimates order;
// the headline numbers first.
inline constexpr HeadlineNumber kWaveNumbers[] = {
    {"speed", &WaveSummary::speed, &WaveErrors::speed},
    {"amplitude", &WaveSummary::amplitude, &WaveErrors::amplitude},
    {"phi_plateau", &WaveSummary::phi_plateau, &WaveErrors::phi_plateau},
    {"phi_min", &WaveSummary::phi_min, &WaveErrors::phi_min},
    {"phi_max", &WaveSummary::phi_max, &WaveErrors::phi_max},
    {"box_temperature", &WaveSummary::box_temperature, &WaveErrors::box_temperature},
    {"box_pressure", &WaveSummary::box_pressure, &WaveErrors::box_pressure},
    {"plug_fraction", &WaveSummary::plug_fraction, &WaveErrors::plug_fraction}};

// How the errors were made (core/statistics.hpp). The snapshots of each used realization are
// cut into contiguous blocks of `block_snapshots` (the last block takes the remainder); every
// number is recomputed on kBootstrapResamples resamples of the B blocks drawn with replacement
// (`replicas`), and the standard deviation over them is its standard error (the block
// bootstrap; the speed's error comes from its phase increments instead, see add_errors). The
// block length is kBlockTaus times the largest integrated autocorrelation time of the
// headline series of any realization (|c_k*|, the phase increment, the box T and Tr(sigma)/3),
// cut to leave at least kMinResampleBlocks blocks.
struct WaveErrorInfo {
    WaveErrors sem;      // block bootstrap over the blocks of all used realizations
    WaveErrors between;  // sd/sqrt(R) of the per-realization values (R >= 2)
    // Each used realization's own value (its blocks alone, in the common frame) and error (R >=
    // 2): the speed's from its own phase increments; the others are the within-realization
    // error of a stratified bootstrap (each realization resamples its own blocks) scaled to
    // its share of the snapshots, sqrt(N / n_r), which holds when the realizations are
    // statistically alike, the hypothesis that stats::consistency then tests (realization_errors
    // in dem/wave_average.cpp). Empty for the parts of a window (CombineOptions::reference).
    std::vector<WaveSummary> realization_values;
    std::vector<WaveErrors> realization_sem;
    int blocks = 0;  // B (0: too few snapshots, no errors)
    std::size_t block_snapshots = 0;
    double block_time = 0.0;    // block_snapshots * snapshot interval
    double tau_int = 0.0;       // the largest tau_int, in snapshots
    std::string tau_series;     // which series it came from
    bool short_blocks = false;  // blocks shorter than kBlockTaus tau
    bool converged = true;      // every headline series had enough data for its tau_int
    // Blocks see only part of the correlation; every bootstrap variance is multiplied by
    // tau_int/tau_L of the slowest series (stats::block_variance_correction), >= 1.
    double variance_correction = 1.0;
    std::vector<double> rho;  // that series' autocorrelation, lag 0..window (snapshots)
};
inline constexpr int kMinResampleBlocks = 10;
inline constexpr int kBootstrapResamples = 200;  // sd estimate to 1/sqrt(2*199) = 5 %

struct PhasePoint {
    double t;
    double theta;            // arg c_k*, in (-pi, pi]
    double theta_unwrapped;  // continuous over the used segment
};

struct WaveResult {
    WaveProfiles profiles;
    WaveSummary summary;
    std::vector<std::vector<PhasePoint>> phases;  // one series per used realization
    WaveErrorInfo errors;
    // The bootstrap resamples' results (profiles without std/sem, and their summaries), for
    // callers that derive further numbers from the profiles (compare/ via results.h5).
    std::vector<WaveProfiles> replicas;
    std::vector<WaveSummary> replica_summaries;
};

// What combine_wave_results computes beyond the plain averages.
struct CombineOptions {
    bool errors = true;  // block bootstrap and between-realization errors
    // Use the part [begin_fraction, fraction) of each realization's averaged segment (error
    // against run time, and the first-half/second-half stationarity check).
    double begin_fraction = 0.0;
    double fraction = 1.0;
    // Take the correlation (tau_int and rho, hence the block length and its correction) from
    // this full-window result instead of re-estimating it on a part of the data: a part is
    // shorter, and its own tau_int estimate is biased low.
    const WaveErrorInfo* reference = nullptr;
};

// Accumulates coarse-grained snapshots and produces the wave frame averages.
class WaveAnalyzer {
  public:
    WaveAnalyzer(const CoarseGrid& grid, std::uint32_t mask, const WaveOptions& options);

    // Snapshots must come in time order; the profile must be on this grid with this mask.
    // Samples added since the last snapshot (add_sample) are moved to the wave position at t
    // and averaged with it into the snapshot's record (see add_sample).
    void add(Phase phase, double t, const CoarseProfile& profile);
    // coarse.samples_per_snapshot > 1: a coarse-grained sample between two snapshots, held until
    // the next add(). There, with k = argmax_n |c_n| of the snapshot's phi and the phase
    // increment d = arg c_k(snapshot) - arg c_k(reference) wrapped to (-pi, pi] (reference: the
    // previous record's phi at its time, else the first held sample), the wave is taken to move
    // at constant speed between the reference and the snapshot, so a sample at t_j is shifted by
    // -(d lambda/2 pi)(t - t_j)/(t - t_ref) (periodic linear interpolation on the fine grid)
    // before the point-by-point mean over the samples and the snapshot (non-finite values
    // skipped). The record's spectrum, void count and phase then come from that mean.
    void add_sample(double t, const CoarseProfile& profile);
    std::size_t pending_samples() const { return pending_.size(); }
    bool spinup_complete() const;

    const CoarseGrid& grid() const { return grid_; }
    std::uint32_t mask() const { return mask_; }
    int max_mode() const { return nmax_; }
    const WaveOptions& options() const { return options_; }
    std::size_t average_snapshots() const { return avg_.size(); }
    const std::vector<ModeWindow>& spinup_windows() const { return spin_windows_; }
    // Mode windows of the averaging phase.
    std::vector<ModeWindow> average_windows() const;

    WaveResult result() const;

    std::vector<std::uint8_t> save_state() const;
    void restore_state(const std::vector<std::uint8_t>& bytes);

    // One stored snapshot (internal to the wave code; public for combine_wave_results).
    struct Record {
        double t = 0.0;
        int voids = 0;
        std::vector<double> spectrum;  // |c_n|, n = 1..nmax
        std::vector<double> fields;    // active fields (slot order), averaging phase only
    };
    const std::vector<Record>& average_records() const { return avg_; }
    const std::vector<int>& slots() const { return slots_; }

  private:
    Record make_record(double t, const CoarseProfile& p, bool keep_fields) const;
    // The snapshot averaged with the pending samples (add_sample); clears them.
    CoarseProfile with_samples(double t, const CoarseProfile& p);
    void rebuild_spin_windows();

    CoarseGrid grid_;
    std::uint32_t mask_;
    WaveOptions options_;
    int nmax_;
    std::vector<int> slots_;  // CoarseField indices present in mask_, ascending
    std::vector<Record> spin_, avg_;
    std::vector<ModeWindow> spin_windows_;  // derived from spin_ (rebuilt on restore)
    struct Sample {
        double t = 0.0;
        std::vector<double> fields;  // slot order, like Record::fields
    };
    std::vector<Sample> pending_;  // samples since the last snapshot
    double last_t_ = 0.0;          // time and phi of the last record (the phase reference)
    std::vector<double> last_phi_;
};

// Periodic linear interpolation of a fine-grid field at any position x.
double interp_periodic(const double* f, const CoarseGrid& g, double x);

// The index of field f among an analyzer's slots (WaveAnalyzer::slots()), -1 if it was not
// observed.
int slot_in(const std::vector<int>& slots, CoarseField f);

// The mode decision over records [first, last).
ModeWindow decide_mode(const std::vector<WaveAnalyzer::Record>& r, std::size_t first,
                       std::size_t last);

// Pools several realizations (each folded with its own phase) into one result.
WaveResult combine_wave_results(const std::vector<const WaveAnalyzer*>& realizations,
                                const CombineOptions& options = {});

// Did the wave travel? A pattern of voids that stands still is not a travelling wave: a
// defluidized bed whose packing froze with a modulation in it (issue 15: at phi_avg 0.54 the
// 10 x 10 x 6 box came to rest with box T 8.7e-9 and speed 5e-6, against T 1.1e-3 and speed
// 0.27 at L_z 4.5), and its "speed" is creep, not a wave speed. Travel = |c| D / lambda, in
// wavelengths, over D, the mean time span of a used realization's phase series, with its
// error from the speed's. The wave travels unless it is resolved to have moved less than
// kMinTravelledWavelengths: travel + 2 sem < 0.5. Half a wavelength, so that the averages in
// the co-travelling frame have seen the wave at every phase of the box; the waves measured so
// far travel hundreds (speed 0.27 - 0.56 over 200 - 1000 time units on lambda 4.5 - 24).
inline constexpr double kMinTravelledWavelengths = 0.5;
struct WaveTravel {
    double wavelengths = std::numeric_limits<double>::quiet_NaN();
    double wavelengths_sem = std::numeric_limits<double>::quiet_NaN();
    double duration = std::numeric_limits<double>::quiet_NaN();  // D
    bool travelling = false;  // a wave is present (WaveSummary::present) and it travelled
};
WaveTravel wave_travel(const WaveResult& w);

// dem.t_average = "auto": have the headline numbers met their target (a relative standard
// error <= target)? Never before kMinResampleBlocks blocks and converged errors, and never
// without a wave. A wave present but not travelling (wave_travel) has no speed to resolve
// relative to itself (it is zero within its error): its speed is not held to the target, the
// amplitude and the plateau are. Deterministic in the result, so a resumed run stops at the
// same step.
bool averaging_target_met(const WaveResult& w, double target);

}  // namespace bedwave::dem
