// Discrepancy metrics between KTGM and the DEM (SPEC 5): relative error
// (Q_KTGM - Q_DEM)/Q_DEM over the valid points of a branch (both finite, Q_DEM != 0, KTGM not
// masked), summarised by the median and mean of its absolute value, with the count. And the
// compaction/dilation ratio of T and Tr(sigma)/3 at equal phi (paper: the compaction branch is
// hotter and more compressed than the dilation branch at the same phi).
#pragma once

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
};
RatioStats compaction_dilation_ratios(const Branch& compaction, const BulkEstimate& bulk);

// Median of the finite values (NaN when none).
double finite_median(std::vector<double> v);
double finite_mean(const std::vector<double>& v);
double finite_mean_abs(const std::vector<double>& v);

}  // namespace bedwave::compare
