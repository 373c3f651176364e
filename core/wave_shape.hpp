// The shape numbers of a volume-fraction profile that the DEM wave (dem/wave_average.cpp), the
// two-fluid wave (continuum/travelling_wave.cpp) and the comparison (compare/) all quote, in
// one place (SPEC 2.6): the plateau volume fraction is the mean phi where phi >= max phi -
// kPlateauBand.
#pragma once

#include <algorithm>
#include <limits>
#include <span>

namespace bedwave {

inline constexpr double kPlateauBand = 0.01;

// Mean of the values within kPlateauBand of the largest, given that largest (phi_max of the
// profile). Summed in profile order, so every caller gets the same bits.
inline double plateau_phi(std::span<const double> phi, double phi_max) {
    double s = 0.0;
    int n = 0;
    for (double v : phi)
        if (v >= phi_max - kPlateauBand) {
            s += v;
            ++n;
        }
    return s / n;
}

// The same with the profile's own maximum (NaN for an empty profile).
inline double plateau_phi(std::span<const double> phi) {
    if (phi.empty()) return std::numeric_limits<double>::quiet_NaN();
    return plateau_phi(phi, *std::max_element(phi.begin(), phi.end()));
}

}  // namespace bedwave
