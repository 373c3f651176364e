// Two-fluid parameter sets and the growth/phase fit shared by the continuum tests (one copy
// instead of one per test file).
#pragma once

#include <complex>
#include <cstddef>
#include <vector>

#include "closures/g0.hpp"
#include "continuum/model.hpp"

namespace bedwave::continuum::test {

// The isothermal model at (phi_avg, T) with g0 and St 55 (length: TfmParams' default unless
// given).
inline TfmParams isothermal(double phi_avg, double T, closures::G0Kind g0, double length = 0.0) {
    TfmParams p;
    p.model = TfmModel::Isothermal;
    p.T_iso = T;
    p.ktgm.g0 = g0;
    p.phi_avg = phi_avg;
    if (length > 0.0) p.length = length;
    p.stokes = 55.0;
    return p;
}

// The ktgm model at phi_avg with g0 (the rest TfmParams' defaults).
inline TfmParams ktgm(double phi_avg, closures::G0Kind g0) {
    TfmParams p;
    p.model = TfmModel::Ktgm;
    p.phi_avg = phi_avg;
    p.ktgm.g0 = g0;
    return p;
}

// Isothermal, phi 0.44, T 0.01, Carnahan-Starling, St 55, e 0.9: Hopf point at k_c = 1.665
// (lambda_c = 3.774), supercritical.
inline TfmParams isothermal_hopf_044() {
    TfmParams p = isothermal(0.44, 0.01, closures::G0Kind::CarnahanStarling);
    p.ktgm.restitution = 0.9;
    return p;
}

// Least-squares slope of y against t.
inline double ls_slope(const std::vector<double>& t, const std::vector<double>& y) {
    double tm = 0, ym = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
        tm += t[i] / static_cast<double>(t.size());
        ym += y[i] / static_cast<double>(t.size());
    }
    double nu = 0, de = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
        nu += (t[i] - tm) * (y[i] - ym);
        de += (t[i] - tm) * (t[i] - tm);
    }
    return nu / de;
}

}  // namespace bedwave::continuum::test
