#include "continuum/newton.hpp"

#include <Eigen/SparseLU>

#include "closures/scalar.hpp"

namespace bedwave::continuum {

NewtonReport newton(const NewtonProblem& pb, Eigen::VectorXd& y, const NewtonOptions& opt) {
    NewtonReport rep;
    Eigen::VectorXd F;
    std::string why;
    if (!pb.residual(y, F, &why)) {
        rep.message = "initial guess outside the closures' domain (" + why + ")";
        return rep;
    }
    Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu;
    for (int it = 0; it <= opt.max_iterations; ++it) {
        rep.iterations = it;
        rep.residual = pb.convergence_norm(y);
        if (rep.residual < opt.tolerance) {
            rep.converged = true;
            rep.message = "converged";
            return rep;
        }
        if (it == opt.max_iterations) break;
        Eigen::SparseMatrix<double> J;
        try {
            J = pb.jacobian(y, F);
        } catch (const closures::DomainError& e) {
            // A finite-difference probe left the domain (phi within ~1e-8 of phi_max).
            rep.message = std::string("Jacobian probe outside the closures' domain: ") + e.what();
            return rep;
        }
        J.makeCompressed();
        lu.compute(J);
        if (lu.info() != Eigen::Success) {
            rep.message = "singular Jacobian at Newton iteration " + std::to_string(it);
            if (!pb.singular_hint.empty()) rep.message += " (" + pb.singular_hint + ")";
            return rep;
        }
        const Eigen::VectorXd dy = lu.solve(-F);
        if (!dy.allFinite()) {
            rep.message = "linear solve failed at Newton iteration " + std::to_string(it);
            return rep;
        }
        // Backtracking on |F|_2 (Armijo with a small slope factor).
        const double f0 = F.norm();
        double lam = 1.0;
        bool accepted = false;
        Eigen::VectorXd yt, Ft;
        for (int b = 0; b <= opt.max_backtracks; ++b, lam *= 0.5) {
            yt = y + lam * dy;
            if (pb.residual(yt, Ft, nullptr) && Ft.norm() <= (1.0 - 1e-4 * lam) * f0) {
                accepted = true;
                break;
            }
        }
        if (!accepted) {
            // Close to convergence the FD Jacobian's error can stall the decrease at round-off;
            // accept a full step that does not increase |F| much and let the test decide.
            yt = y + dy;
            if (!(pb.residual(yt, Ft, nullptr) && Ft.norm() <= 2.0 * f0)) {
                rep.message = "line search failed at Newton iteration " + std::to_string(it) +
                              " (|F| = " + std::to_string(f0) + ")";
                return rep;
            }
        }
        y = yt;
        F = Ft;
    }
    rep.message = "no convergence in " + std::to_string(opt.max_iterations) +
                  " Newton iterations (residual " + std::to_string(rep.residual) + ")";
    return rep;
}

}  // namespace bedwave::continuum
