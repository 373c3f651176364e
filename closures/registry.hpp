// Run-time choice of closures by name: one explicit table per slot (g0 in g0.cpp, drag in
// drag.cpp). This header evaluates the whole KTGM set at one state, for the command line,
// the comparison layer and tests.
#pragma once

#include <optional>
#include <string>

#include "closures/drag.hpp"
#include "closures/g0.hpp"
#include "closures/ktgm.hpp"

namespace bedwave::closures {

struct ClosureValues {
    double g0 = 0, pressure = 0, shear_viscosity = 0, bulk_viscosity = 0, conductivity = 0,
           dissipation = 0;
    std::optional<double> drag_beta;  // with a Stokes number
};

// Evaluate every KTGM closure at (phi, T). Throws DomainError outside the domain.
ClosureValues evaluate_all(double phi, double T, const KtgmParams& p,
                           std::optional<double> stokes = std::nullopt);

// For measured data (compare/): NaN instead of an error where phi >= phi_max, and valid=false.
struct MaskedValues {
    ClosureValues values;
    bool valid = true;
};
MaskedValues evaluate_all_masked(double phi, double T, const KtgmParams& p,
                                 std::optional<double> stokes = std::nullopt);

}  // namespace bedwave::closures
