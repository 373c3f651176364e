// PETSc TS backend: agreement with IDA (same semi-discrete model, two independent time
// integrators), with itself on 1 vs N MPI ranks, conservation, and a named failure.
//
// Run serially by ctest, and under `mpiexec -n 2` by tests/continuum.cmake: then the World
// integrator is distributed over 2 ranks and compared with the Self (1-rank) integrator
// on every rank.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "continuum/ida_integrator.hpp"
#include "continuum/petsc_integrator.hpp"
#include "continuum/tfm_run.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

namespace {

// The Hopf case of the IDA test (isothermal phi 0.44, T 1e-3, L 5: s = 0.110 + 0.833 i),
// started at a finite amplitude so that the nonlinear terms matter.
TfmParams hopf_case(TfmModel model = TfmModel::Isothermal) {
    TfmParams p;
    p.model = model;
    p.T_iso = 1e-3;
    p.ktgm.g0 = closures::G0Kind::LunSavage;
    p.phi_avg = 0.44;
    p.length = 5.0;
    p.stokes = 55.0;
    return p;
}

std::vector<double> disturbed(const FiniteVolume1D& fv, double amp, double T0) {
    const int n = fv.cells();
    std::vector<double> phi(n), v(n, 0.0), T(n, T0);
    for (int i = 0; i < n; ++i) {
        phi[i] = fv.params().phi_avg *
                 (1.0 + amp * std::cos(2 * closures::kPi * fv.z(i) / fv.params().length));
    }
    return fv.pack(phi, v, fv.params().isothermal() ? std::vector<double>{} : T);
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
    double m = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
    return m;
}

IntegratorOptions tight(double t_end) {
    IntegratorOptions o;
    o.rtol = 1e-8;
    o.atol = 1e-11;
    o.t_end = t_end;
    o.output_interval = t_end / 4;
    return o;
}

}  // namespace

TEST(ContinuumPetsc, BdfAndArkimexAgreeWithIda) {
    const TfmParams p = hopf_case();
    FiniteVolume1D fv(p, 80);
    const auto u0 = disturbed(fv, 0.05, 0.0);
    const IntegratorOptions o = tight(8.0);
    IdaIntegrator ida;
    const auto ri = ida.integrate(fv, u0, o);
    ASSERT_TRUE(ri.completed) << ri.failure;
    for (const char* scheme : {"bdf", "arkimex"}) {
        IntegratorOptions op = o;
        op.petsc_scheme = scheme;
        PetscIntegrator ts(PetscComm::World);
        const auto rp = ts.integrate(fv, u0, op);
        ASSERT_TRUE(rp.completed) << scheme << ": " << rp.failure;
        ASSERT_EQ(rp.snapshots.size(), ri.snapshots.size());
        // Both integrate the same ODE/DAE to rtol 1e-8: the difference of the profiles after
        // a growth of the disturbance by ~2.4 is of the order of the accumulated local errors
        // (1e-8 relative per unit time): 1e-5 absolute in phi v is a safe bound that a wrong
        // j, frame or sign would exceed by orders of magnitude.
        for (std::size_t k = 0; k < rp.snapshots.size(); ++k) {
            EXPECT_NEAR(rp.snapshots[k].t, ri.snapshots[k].t, 1e-12);
            EXPECT_LT(max_abs_diff(rp.snapshots[k].u, ri.snapshots[k].u), 1e-5)
                << scheme << " t = " << rp.snapshots[k].t;
            EXPECT_NEAR(rp.snapshots[k].j, ri.snapshots[k].j, 1e-7);
        }
        // The run did change the state (else agreement would be trivial).
        EXPECT_GT(max_abs_diff(rp.snapshots.back().u, u0), 1e-2);
        EXPECT_GT(rp.stats.steps, 0);
        EXPECT_GT(rp.stats.linear_iterations, 0);
        // Mass: the mass rows of every Newton and Krylov correction sum to zero (they do not
        // depend on j), so Int phi is kept to round-off.
        for (const auto& s : rp.snapshots) {
            EXPECT_NEAR(fv.total_mass(s.u.data()), fv.total_mass(u0.data()), 1e-12);
        }
    }
}

TEST(ContinuumPetsc, OneRankAndAllRanksAgree) {
    // ktgm, moving frame: everything the distributed residual does (ghost exchange, the
    // Allreduce for j, the colouring across rank boundaries).
    // tests/continuum.cmake runs this under mpiexec -n 2 and says so in the environment:
    // make sure the World integrator really is distributed then.
    if (const char* want = std::getenv("BEDWAVE_EXPECT_RANKS")) {
        ASSERT_EQ(petsc_world_size(), std::stoi(want));
    }
    TfmParams p = hopf_case(TfmModel::Ktgm);
    FiniteVolume1D fv(p, 60);
    const auto u0 = disturbed(fv, 0.05, 0.05);
    IntegratorOptions o = tight(2.0);
    o.frame_speed = 0.4;
    PetscIntegrator world(PetscComm::World), self(PetscComm::Self);
    const auto rw = world.integrate(fv, u0, o);
    const auto rs = self.integrate(fv, u0, o);
    ASSERT_TRUE(rw.completed) << rw.failure;
    ASSERT_TRUE(rs.completed) << rs.failure;
    ASSERT_EQ(rw.snapshots.size(), rs.snapshots.size());
    // Same scheme, same steps up to the parallel preconditioner (block Jacobi vs ILU) and
    // summation order: the results differ at the level of the nonlinear/linear solver
    // tolerances, far below the time-integration error (rtol 1e-8).
    for (std::size_t k = 0; k < rw.snapshots.size(); ++k) {
        EXPECT_LT(max_abs_diff(rw.snapshots[k].u, rs.snapshots[k].u), 1e-6)
            << "t = " << rw.snapshots[k].t << " on " << petsc_world_size() << " ranks";
    }
    EXPECT_GT(max_abs_diff(rw.snapshots.back().u, u0), 1e-3);
}

TEST(ContinuumPetsc, PhiDrivenToPhiMaxStopsWithTheCause) {
    TfmParams p = hopf_case();
    p.ktgm.g0 = closures::G0Kind::CarnahanStarling;  // does not diverge: phi can overshoot
    p.T_iso = 1e-4;
    FiniteVolume1D fv(p, 50);
    std::vector<double> phi(fv.cells(), p.phi_avg), v(fv.cells());
    for (int i = 0; i < fv.cells(); ++i) {
        v[i] = -4.0 * std::sin(2 * closures::kPi * (fv.z(i) - 2.5) / p.length);
    }
    IntegratorOptions o;
    o.t_end = 5.0;
    o.output_interval = 0.05;
    const auto r = run_tfm(fv, fv.pack(phi, v, {}), "petsc", o, TfmRunOptions{true, false});
    EXPECT_FALSE(r.completed);
    EXPECT_NE(r.failure.find("phi_max"), std::string::npos) << r.failure;
    EXPECT_GT(r.t_reached, 0.0);
    EXPECT_LT(r.t_reached, 1.0);
    EXPECT_GE(r.snapshots.size(), 2u);
}
