// Rumpf's tensile strength of an assembly of equal cohesive spheres (H. Rumpf, Chem. Ing. Tech.
// 30, 144 (1958) and 34, 1 (1962)): the force of every bond across a plane, for a random
// packing of porosity eps whose coordination number k satisfies k eps ~ pi,
//
//     sigma_t = (9/8) ((1 - eps)/eps) F_max / d^2,      eps = 1 - phi,
//
// F_max the largest attractive force of one bond (for the van der Waals law of SPEC 2.2 the
// force at contact, Bo pi/6 in units of rho_s g d_p^3) and d the diameter (1). Rumpf breaks
// the assembly isotropically, every bond at once; the paper's cohesive beds break along their
// weakest plane, and it measured a tensile strength about an order of magnitude below this.
// Dimensionless like the DEM stress (rho_s g d_p). Valid for phi in (0, 1); refuses others.
#pragma once

#include <string>

#include "closures/scalar.hpp"

namespace bedwave::closures {

template <class S>
S rumpf_tensile_strength(const S& phi, double force_at_contact) {
    const double p = value_of(phi);
    if (!(p > 0.0 && p < 1.0)) {
        throw DomainError("Rumpf tensile strength: phi = " + std::to_string(p) + " outside (0, 1)");
    }
    const S eps = 1.0 - phi;
    return (9.0 / 8.0) * ((1.0 - eps) / eps) * force_at_contact;
}

}  // namespace bedwave::closures
