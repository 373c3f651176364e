// Effective transport coefficients measured from the DEM stresses (paper Sec. IV.B):
//
//   shear [mu_s]:  sigma_zz - Tr(sigma)/3 = -(4/3) mu_s du_z/dz
//       -> mu_s = -(3/4) (sigma_zz - Tr(sigma)/3) / (du_z/dz), on either branch;
//   bulk, compaction branch, with the dilation branch at the same phi standing in for p_s
//   (p_s|dil ~ Tr(sigma)/3|dil, the paper's argument that mu_b du/dz is small there):
//     [compute]:  Tr/3|comp = Tr/3|dil - mu_b du_z/dz|comp
//         -> mu_b = (Tr/3|dil(phi) - Tr/3|comp) / (du_z/dz)|comp
//     [compute2]: Tr/3|comp = Tr/3|dil (T_comp / T_dil) - mu_b du_z/dz|comp
//         -> mu_b = (Tr/3|dil(phi) T_comp / T_dil(phi) - Tr/3|comp) / (du_z/dz)|comp
// All are also given divided by sqrt(T), as in the paper's figures (KTGM mu ~ sqrt(T)).
// Points with |du_z/dz| < threshold sqrt(T) are NaN (division by a rate that is noise), and
// compaction points outside the dilation branch's phi range are NaN with in_range = 0.
// Uncertainties: first-order propagation of the snapshot stds, treating the inputs as
// independent (they are not: sigma_zz and Tr(sigma) share a component, so the stated std is
// an estimate, not a bound).
#pragma once

#include <vector>

#include "compare/branches.hpp"
#include "compare/interpolation.hpp"

namespace bedwave::compare {

struct ShearEstimate {
    std::vector<double> mu_s, mu_s_std, mu_s_over_sqrtT, mu_s_over_sqrtT_std;
};

// mu_s by [mu_s] on one branch.
ShearEstimate estimate_shear_viscosity(const Branch& b, double threshold = 0.02);

struct BulkEstimate {
    // The dilation branch at the compaction points' phi.
    std::vector<double> pressure_dil, T_dil;
    std::vector<int> in_range;  // 1 where the dilation data cover the point's phi
    std::vector<double> mu_b, mu_b_std, mu_b_over_sqrtT, mu_b_over_sqrtT_std;      // [compute]
    std::vector<double> mu_b2, mu_b2_std, mu_b2_over_sqrtT, mu_b2_over_sqrtT_std;  // [compute2]
};

// mu_b on the compaction branch by [compute] and [compute2].
BulkEstimate estimate_bulk_viscosity(const Branch& compaction, const Branch& dilation,
                                     InterpKind interp = InterpKind::Linear,
                                     double threshold = 0.02);

}  // namespace bedwave::compare
