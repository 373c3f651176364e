// KTGM closures evaluated at the DEM's local state (phi, T) of each branch point, for each g0
// model (SPEC 5; paper Figs. pressure, viscosities, rdf). Where phi >= phi_max (a plug) the
// values are NaN and valid = false instead of an error (SPEC 3, closures::evaluate_all_masked);
// the same mask is applied to the non-diverging Carnahan-Starling form, because KTGM beyond the
// packing limit is not a prediction.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "compare/branches.hpp"

namespace bedwave::compare {

struct KtgmPrediction {
    std::string g0_model;
    double phi_max = 0.63;
    std::vector<double> g0, pressure, shear_viscosity, bulk_viscosity;  // p_s, mu_s, mu_b
    // EOS factor 1 + 2 (1 + e) phi g0 of the model and the measured 1 + 2 (1 + e) phi g_contact
    // (paper Fig. rdf compares them; p_s = phi T times this factor).
    std::vector<double> eos_factor, eos_factor_measured, eos_factor_measured_std;
    std::vector<int> valid;  // 1 evaluated, 0 masked (phi >= phi_max)
};

// phi_max: nullopt -> the model's registry default (0.63; 0.64356 for ma-ahmadi).
// Throws closures::DomainError for an unknown model name.
KtgmPrediction evaluate_ktgm(const Branch& b, const std::string& g0_model, double restitution,
                             std::optional<double> phi_max = std::nullopt);

}  // namespace bedwave::compare
