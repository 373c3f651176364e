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

// The phi above which the averaged wave profile belongs to the plug (summary
// dem.estimates.plug_fraction; the report's captions quote it).
inline constexpr double kPlugFractionPhi = 0.55;

// The share of one wavelength where phi > threshold, for a periodic profile on evenly spaced
// points, phi piecewise linear between them: it moves continuously with the profile, so its
// block bootstrap gives a standard error (a count of points above the threshold moves in steps
// of 1/n, and every resample of a developed wave gave the same count: sem 0). NaN when empty.
inline double fraction_above(std::span<const double> phi, double threshold) {
    const std::size_t n = phi.size();
    if (n == 0) return std::numeric_limits<double>::quiet_NaN();
    double above = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double a = phi[i] - threshold, b = phi[i + 1 == n ? 0 : i + 1] - threshold;
        if (a > 0.0 && b > 0.0) {
            above += 1.0;
        } else if (a > 0.0) {
            above += a / (a - b);  // the crossing inside the interval
        } else if (b > 0.0) {
            above += b / (b - a);
        }
    }
    return above / static_cast<double>(n);
}

}  // namespace bedwave
