// Discrepancy metrics between KTGM and the DEM (SPEC 5): relative error
// (Q_KTGM - Q_DEM)/Q_DEM over the valid points of a branch (both finite, Q_DEM != 0, KTGM not
// masked), summarised by the median and mean of its absolute value, with the count. And the
// compaction/dilation ratio of T and Tr(sigma)/3 at equal phi (paper: the compaction branch is
// hotter and more compressed than the dilation branch at the same phi).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "compare/branches.hpp"
#include "compare/estimators.hpp"

namespace bedwave::compare {

struct ErrorStats {
    double median_abs = 0.0;  // NaN when count = 0
    double mean_abs = 0.0;
    double mean_signed = 0.0;  // > 0: KTGM above the DEM
    std::size_t count = 0;
};

// Relative error per point (NaN where not valid) and its summary.
std::vector<double> relative_errors(const std::vector<double>& model,
                                    const std::vector<double>& measured);
ErrorStats error_stats(const std::vector<double>& rel_errors);

struct RatioStats {
    std::vector<double> T_ratio, pressure_ratio;  // per compaction point, NaN outside range
    double T_median = 0.0, T_mean = 0.0, pressure_median = 0.0, pressure_mean = 0.0;
    std::size_t count = 0;
    // Path dependence of the EOS and of the RDF (paper Figs. path_stressVFs (c), rdf): the
    // reduced pressure Tr(sigma)/(3 phi T) (= pressure_ratio / T_ratio at equal phi) and g at
    // contact, compaction over dilation at equal phi. 1 = no path dependence.
    std::vector<double> reduced_pressure_ratio, g_contact_ratio;
    double reduced_pressure_median = 0.0, g_contact_median = 0.0;  // NaN when none
    // The same medians off the plateau, over the compaction points with phi below the
    // largest compaction phi minus kPlateauMargin: most compaction points of a plug-like wave
    // sit in the plug, where both branches meet at random close packing, and they would set
    // the median however different the branches are below it.
    double reduced_pressure_median_off_plateau = 0.0, g_contact_median_off_plateau = 0.0;
    // The ratios as one number each that a point set cannot move (issue 13): the median over
    // the branch's points weights phi by where the points sit, and a plug-like wave puts most
    // of them in the plug and on the steep rise below it (at vfs 0.52 the per-point T ratio
    // spans 4 - 135 and its median moved by 50 % between neighbouring points). band_T and
    // band_pressure are the geometric means over phi, exp(mean of log ratio on a uniform phi
    // grid of kBandSamples points), of the ratio interpolated (linearly in log ratio) along the
    // compaction branch, across the middle half of the phi range of its points with a finite
    // ratio: [lo + r/4, lo + 3r/4], r = hi - lo, away from both the dilute end and the plug.
    // NaN with fewer than 2 such points.
    double band_T = 0.0, band_pressure = 0.0, band_phi_lo = 0.0, band_phi_hi = 0.0;
    // The ratios at the stated volume fractions kStatedPhi, interpolated the same way (NaN
    // outside the range of the branch's points with a finite ratio): comparable between runs
    // of different phi_avg.
    std::vector<double> T_at_stated_phi, pressure_at_stated_phi;
};
inline constexpr double kPlateauMargin = 0.05;
inline constexpr std::size_t kBandSamples = 201;
inline constexpr std::array<double, 3> kStatedPhi = {0.3, 0.4, 0.5};
// dilation: the branch whose g_contact is interpolated at the compaction points' phi (null:
// g_contact_ratio all NaN).
RatioStats compaction_dilation_ratios(const Branch& compaction, const BulkEstimate& bulk,
                                      const Branch* dilation = nullptr);

// Median of the finite values (NaN when none).
double finite_median(std::vector<double> v);
double finite_mean(const std::vector<double>& v);
double finite_mean_abs(const std::vector<double>& v);

}  // namespace bedwave::compare
