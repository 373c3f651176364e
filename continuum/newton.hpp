// The one Newton solver of the continuum code: damped Newton on F(y) = 0 with a sparse
// Jacobian factorised by Eigen::SparseLU (COLAMD ordering) and a backtracking line search on
// |F|_2 (Armijo, slope factor 1e-4, halvings) that also backs off when a trial state leaves
// the closures' domain. Close to convergence, where a finite-difference Jacobian's error can
// stall the decrease at round-off, a full step that does not raise |F| more than 2x is taken
// and the convergence test decides. Used by the travelling-wave BVP and its continuation
// (travelling_wave.cpp, continuation.cpp) through NewtonProblem; a new nonlinear solve
// supplies its residual, Jacobian and convergence measure and gets the same safeguards and
// messages.
//
// Why not KINSOL or SNES: their line searches differ in detail, so the BVP's iterates and
// iteration counts (reported in summary.json) would change; this file is the single place a
// switch would be made.
#pragma once

#include <functional>
#include <string>

#include <Eigen/Dense>
#include <Eigen/Sparse>

namespace bedwave::continuum {

struct NewtonOptions {
    int max_iterations = 40;
    double tolerance = 1e-10;  // on convergence_norm
    int max_backtracks = 12;   // line search halvings per Newton step
};

struct NewtonProblem {
    // F at y; false, with the reason in *why when why is non-null, when y is outside the
    // model's domain or F is not finite.
    std::function<bool(const Eigen::VectorXd& y, Eigen::VectorXd& F, std::string* why)> residual;
    // dF/dy at y, given F = residual(y). May throw closures::DomainError (a finite-difference
    // probe outside the domain): the solve then stops with that reason.
    std::function<Eigen::SparseMatrix<double>(const Eigen::VectorXd& y, const Eigen::VectorXd& F)>
        jacobian;
    // The measure the tolerance applies to (e.g. the max-norm of every unreplaced row).
    std::function<double(const Eigen::VectorXd& y)> convergence_norm;
    // Appended to the "singular Jacobian" message: what a singular matrix means here.
    std::string singular_hint;
};

struct NewtonReport {
    bool converged = false;
    int iterations = 0;
    double residual = 0.0;  // convergence_norm at the last iterate
    std::string message;
};

// On return y holds the last iterate. Does not throw for a failed solve.
NewtonReport newton(const NewtonProblem& problem, Eigen::VectorXd& y, const NewtonOptions& opt);

}  // namespace bedwave::continuum
