// Standard errors of means of correlated series, and of numbers derived from them.
//
// A time series from a simulation (snapshots of a DEM run) is correlated: its naive standard
// error s/sqrt(n) is too small by the factor sqrt(2 tau_int), tau_int the integrated
// autocorrelation time. Estimators used throughout bedwave:
//
// - The integrated autocorrelation time with Sokal's automatic window (Sokal, "Monte Carlo
//   methods in statistical mechanics", 1996; Madras and Sokal 1988): tau(M) = 1/2 + Sum_{t=1}^M
//   rho(t), M the smallest lag with M >= c tau(M), c = 6. sem = sqrt(2 tau s^2/n); the error of
//   tau is tau sqrt(2 (2M + 1)/n). This is the primary error of a scalar series (series_error).
// - Blocking (Flyvbjerg and Petersen, J. Chem. Phys. 91, 461 (1989)) is reported beside it as a
//   diagnostic curve: at level l the series has n_l = n/2^l block means and sem_l =
//   sqrt(var_l/(n_l - 1)), with its own error sem_l/sqrt(2 (n_l - 1)). Measured on AR(1) data
//   (rho 0.9, 1000 series of 4096 samples, the honesty test of tests/unit/core_statistics.cpp):
//   a plateau picked by Jonsson's test (Phys. Rev. E 98, 043304 (2018)) gave mean z^2 = 1.5,
//   i.e. errors about 20 % low, because block means of length L keep a deficit of about tau/L
//   in their variance; the windowed tau_int passes the same test, so it is the one used.
// - The block bootstrap (Kuensch 1989; non-overlapping blocks, Carlstein 1986): for a derived
//   number f (wave amplitude, speed, a branch ratio, a KTGM relative error), f is recomputed
//   on resamples of the B blocks drawn with replacement; sem = sd of f over the resamples.
//   The block jackknife (one block left out, sem^2 = (B-1)/B Sum_j (f_j - f_.)^2) is kept for
//   smooth statistics and tests. Blocks are made at least kBlockTaus correlation
//   times long (the variance deficit is then <= 1/12).
// - Across R independent realizations: sd/sqrt(R) of the per-realization values.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace bedwave::stats {

struct BlockingLevel {
    std::size_t block_size = 1;  // samples per block (2^l)
    std::size_t blocks = 0;      // n_l
    double sem = 0.0;            // sqrt(var_l/(n_l - 1))
    double sem_error = 0.0;      // sem/sqrt(2 (n_l - 1))
};

// Blocking levels with fewer block means than this are too noisy to overrule the windowed
// estimate (relative error of their sem above 1/sqrt(2*15) = 18 %).
inline constexpr std::size_t kMinBlocks = 16;

// Sokal's window constant, and the block length of the jackknife in units of tau_int.
inline constexpr double kSokalWindow = 6.0;
inline constexpr double kBlockTaus = 12.0;

struct SeriesError {
    std::size_t n = 0;  // finite samples used
    double mean = 0.0;
    double sem = 0.0;        // sqrt(2 tau_int s^2/n) (NaN for n < 2)
    double sem_error = 0.0;  // its own standard error, sem * (tau_error/tau_int)/2
    double naive_sem = 0.0;  // s/sqrt(n), as if uncorrelated
    double tau_int = 0.5;    // integrated autocorrelation time, in samples (1/2: none)
    double tau_error = 0.0;
    std::size_t window = 0;  // Sokal's M
    // The sem has a relative error <= 25 % (about 100 tau_int of data) and the window closed
    // before n/4. When false the series is too short for its correlation time: the sem is
    // then likely too small, and is flagged as a lower bound wherever it is printed.
    bool converged = false;
    std::vector<BlockingLevel> blocking;  // the Flyvbjerg-Petersen curve, for diagnostics
    std::vector<double> rho;              // normalised autocorrelation rho(t), t = 0..window
    // The blocking curve rose significantly above the windowed estimate (a slow component the
    // window missed): sem, tau_int and their errors are then those of that blocking level.
    bool slow_component = false;
};

// Non-finite samples are dropped (a coarse-grained point with no particle under the hat).
SeriesError series_error(std::span<const double> x);

// The Flyvbjerg-Petersen blocking curve alone (levels while n_l >= 2).
std::vector<BlockingLevel> blocking_curve(std::span<const double> x);

// Jackknife standard error from the B leave-one-out values (NaN if B < 2 or any is NaN).
double jackknife_sem(std::span<const double> leave_one_out);

// Block-bootstrap standard error: the standard deviation (n - 1) of the statistic over the
// resamples (each a draw of B blocks with replacement). NaN if fewer than 2 or any is NaN.
// Unlike the delete-one jackknife it stays valid for non-smooth statistics (a maximum, the
// plateau's point set, a median over a branch), where the jackknife was measured to fail: on
// a developed quickstart wave it gave the plateau an error 10x smaller than the spread between
// the two halves of the window.
double bootstrap_sem(std::span<const double> resampled);

// Standard error of the mean of independent values (realizations): sd/sqrt(R). NaN for R < 2.
double sem_independent(std::span<const double> values);

// Do R independent estimates x_k +- s_k of one number agree within their errors? chi2 =
// Sum_k ((x_k - xbar)/s_k)^2, xbar the inverse-variance mean, with R - 1 degrees of freedom;
// p_value = P(chi2_{R-1} >= chi2) (chi2_survival). The Birge ratio sqrt(chi2/(R - 1)) is the
// factor by which the errors would have to grow for the spread to be typical (the Particle
// Data Group's scale factor). A small p_value (bedwave flags p < kConsistencyP) says that the
// errors understate the spread between independent runs: a drift, or two states, or an error
// estimated from too few correlation times. internal_sem = (Sum_k 1/s_k^2)^(-1/2) is the
// error of xbar that the s_k claim, and scaled_sem = birge_ratio x internal_sem the one the
// spread supports (the PDG's scaled error of a weighted mean; for R equal errors it is the
// standard deviation of the x_k over sqrt(R)). All NaN for R < 2 or any value or error missing
// or <= 0.
struct Consistency {
    int dof = 0;  // R - 1
    double chi2 = 0.0, p_value = 0.0, birge_ratio = 0.0;
    double internal_sem = 0.0, scaled_sem = 0.0;
};
Consistency consistency(std::span<const double> values, std::span<const double> sems);
inline constexpr double kConsistencyP = 1e-3;

// P(X >= x) for X ~ chi-square with dof >= 1 degrees of freedom, in closed form (a finite sum
// with erfc for odd dof); 1 for x <= 0.
double chi2_survival(double x, int dof);

// Blocks of L samples see only part of the correlation: the variance of a mean estimated from
// independent-looking blocks is 2 tau_L s^2/n with tau_L = 1/2 + Sum_{t=1}^{L-1} (1 - t/L)
// rho(t), against the true 2 tau_int s^2/n. This returns tau_int/tau_L >= 1 (rho beyond the
// window taken as 0), the factor by which a block-jackknife variance is to be multiplied; exact
// for a mean, an approximation (the slowest series' correlation) for derived numbers.
double block_variance_correction(const SeriesError& e, std::size_t L);

// The block length (in samples) of a block jackknife over n samples whose slowest series has
// tau_int = tau (samples): kBlockTaus tau, but at most n/min_blocks so that at least
// min_blocks blocks remain. `short_blocks` is set when that cap cut the length (the errors are
// then lower bounds, and are flagged).
std::size_t block_length(double tau, std::size_t n, std::size_t min_blocks, bool& short_blocks);

}  // namespace bedwave::stats
