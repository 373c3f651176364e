// SUNDIALS IDA backend (v6 API with SUNContext): variable-order BDF on the DAE
//   F_u = u' - R(u, j) = 0,   F_j = g(u, j) / Q0 = 0,
// with u differential and the mixture flux j algebraic (IDASetId). Q0 = Int q dz at t = 0
// scales the constraint so that F_j has the units of j (then its error weight is j's).
//
// Initial conditions are consistent by construction: g is linear in j, so j0 = solve_j(u0)
// exactly, and u'0 = R(u0, j0); no IDACalcIC needed.
//
// Linear solver: KLU sparse direct with an explicit CSC pattern. The Jacobian
// [cj I - dR/du, -dR/dj; dg/du, dg/dj] / row-scaled is a periodic 5-cell block stencil plus one
// dense column (dR/dj) and one dense row (dg/du). A band solver would need bandwidth ~N for the
// periodic wrap and the dense row/column, or a Schur complement on j with a custom solver;
// KLU takes the pattern as it is and factors it in O(N) fill for this structure. dR/du is
// built by coloured finite differences (FiniteVolume1D::jacobian_colouring: 5 nvar colours,
// so 5 nvar residual evaluations per Jacobian), dR/dj and dg/du are exact (forward AD).
#pragma once

#include "continuum/integrator.hpp"

namespace bedwave::continuum {

class IdaIntegrator final : public TimeIntegrator {
  public:
    std::string name() const override { return "ida"; }
    IntegrationResult integrate(const FiniteVolume1D& fv, const std::vector<double>& u0,
                                const IntegratorOptions& opt,
                                const SnapshotCallback& on_snapshot = {}) override;
};

}  // namespace bedwave::continuum
