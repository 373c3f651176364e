// PETSc TS backend for parallel runs: DMDA (DM_BOUNDARY_PERIODIC, dof = nvar, stencil width
// FiniteVolume1D::kGhost), implicit TSBDF (tfm.petsc_scheme = "bdf", adaptive order 2) or
// TSARKIMEX (fully implicit use of the default ARKIMEX scheme, "arkimex").
//
// The algebraic j is eliminated: g is linear in j, so j(u) = (g phi_avg L + Int q v) / Int q
// is computed inside the residual from the local cells and one MPI_Allreduce of two sums. The
// DAE becomes the ODE du/dt = R(u, j(u)), which couples every cell to every other cell only
// through the scalar j. The Newton matrix is therefore used in two parts:
//  - the preconditioner: coloured finite differences (MatFDColoring from DMCreateColoring) of
//    the local 5-cell stencil, with j frozen within a colour sweep - exact except for the
//    rank-one term (dR/dj)(dj/du);
//  - the operator: matrix-free (-snes_mf_operator), so GMRES sees the full Jacobian including
//    the j coupling and Newton converges quadratically; the rank-one defect costs about one
//    extra Krylov iteration.
// PetscInitialize is called once per process (guarded) and PetscFinalize at exit.
#pragma once

#include "continuum/integrator.hpp"

namespace bedwave::continuum {

enum class PetscComm { World, Self };

class PetscIntegrator final : public TimeIntegrator {
  public:
    // World: the grid is distributed over all MPI ranks (the same call on every rank).
    // Self: this rank alone (the serial reference in the 1-vs-2-rank test).
    explicit PetscIntegrator(PetscComm comm = PetscComm::World) : comm_(comm) {}
    std::string name() const override { return "petsc"; }
    IntegrationResult integrate(const FiniteVolume1D& fv, const std::vector<double>& u0,
                                const IntegratorOptions& opt,
                                const SnapshotCallback& on_snapshot = {}) override;

  private:
    PetscComm comm_;
};

// Initialise PETSc (and MPI, if nobody has) once per process; registers PetscFinalize at exit.
void petsc_ensure_initialized();
// Makes PETSC_COMM_WORLD = MPI_COMM_SELF for this process (PETSc's documented way to run it
// on a sub-communicator: set before PetscInitialize), so PetscComm::World integrators run on
// this rank alone. Used by MPI sweeps (pipeline/stages.cpp), where each point runs on one
// rank. MPI must be initialised already; throws RunError if PETSc is initialised already.
void petsc_use_comm_self();
// Rank and size of PETSC_COMM_WORLD (initialises PETSc).
int petsc_world_rank();
int petsc_world_size();

}  // namespace bedwave::continuum
