// The one coloured finite-difference Jacobian dR/du of the semi-discrete two-fluid model
// (FiniteVolume1D::rhs). Every solver that needs dR/du builds it from here: the IDA and PETSc
// time integrators, the travelling-wave Newton and the wave spectrum. They differ only in
//   - the layout: the whole periodic ring (IDA, the BVP, the spectrum) or one MPI rank's
//     ghosted window (PETSc DMDA local vector: kGhost cells each side of the owned ones);
//   - the step rule (TypicalStep or RelativeStep below);
//   - the scheme: forward differences (one R evaluation per colour, R(u) given) or central
//     (two per colour);
//   - the target: a sink(row, col, dR_row/du_col) called once for every structurally nonzero
//     entry writes into SUNDIALS CSC data, a PETSc Mat, Eigen triplets or a dense matrix.
//
// Columns of one colour have disjoint row sets (FiniteVolume1D::jacobian_colouring), so one R
// evaluation with all of them perturbed gives each column's entries exactly as perturbing it
// alone would: each row of R reads only the cells of its stencil, and holds only one perturbed
// column of the colour (tests/unit/continuum_fd_jacobian.cpp checks this bit for bit against
// column-by-column differences, for both layouts and schemes).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "continuum/discretisation.hpp"

namespace bedwave::continuum {

// h_k = sqrt(eps) max(|u_k|, typ[k mod nvar]), typ = FiniteVolume1D::typical_magnitudes(), and
// the step actually representable (u_k + h_k) - u_k is used: the integrators' rule.
struct TypicalStep {
    std::vector<double> typ;  // nvar values
    static constexpr bool representable = true;
    double operator()(int k, double u) const {
        const double sqrt_eps = std::sqrt(std::numeric_limits<double>::epsilon());
        const auto a = static_cast<std::size_t>(k) % typ.size();
        return sqrt_eps * std::max(std::abs(u), typ[a]);
    }
};

// h_k = rel (|u_k| + floor), used as given: the travelling-wave Newton (rel = fd_step) and the
// spectrum (central differences, rel = 1e-6).
struct RelativeStep {
    double rel = 1.5e-8;
    double floor = 1e-2;
    static constexpr bool representable = false;
    double operator()(int /*k*/, double u) const { return rel * (std::abs(u) + floor); }
};

class ColouredJacobian {
  public:
    // One structurally nonzero entry: the perturbed input it comes from, its row in R (local
    // to the evaluator's output) and its column in the global u.
    struct Entry {
        int input, row, col;
    };

    // The whole ring: input = output = u (fv.size() entries); per colour, the entries in the
    // order of FiniteVolume1D::jacobian_pattern() (column-major), so entry e of the pattern
    // is column col's (e - first entry of col)-th.
    static ColouredJacobian ring(const FiniteVolume1D& fv);
    // One window of a distributed ring: inputs are the ghosted cells first_ghost_cell ..
    // first_ghost_cell + owned + 2 kGhost - 1 (global indices taken modulo N), outputs the
    // owned cells' rows (owned * nvar, local), columns global; per colour, the entries owned
    // cell by cell (row-major).
    static ColouredJacobian window(const FiniteVolume1D& fv, int first_ghost_cell, int owned);

    int inputs() const { return inputs_; }
    int outputs() const { return outputs_; }
    int colours() const { return static_cast<int>(perturb_.size()); }
    // The inputs perturbed together, and the entries they give, per colour.
    const std::vector<int>& perturbed(int colour) const {
        return perturb_[static_cast<std::size_t>(colour)];
    }
    const std::vector<Entry>& entries(int colour) const {
        return entries_[static_cast<std::size_t>(colour)];
    }
    std::size_t nonzeros() const {
        std::size_t s = 0;
        for (const auto& e : entries_) s += e.size();
        return s;
    }

    // Forward differences: eval(const double* u, double* R) on inputs() / outputs() entries;
    // r0 = eval(u). sink(row, col, (R(u + h) - r0)_row / h_col) for every entry. Returns the
    // number of eval calls (colours()). Exceptions of eval (closures::DomainError) propagate.
    template <class Eval, class Step, class Sink>
    int forward(const double* u, const double* r0, Eval&& eval, const Step& step,
                Sink&& sink) const {
        prepare();
        for (int c = 0; c < colours(); ++c) {
            std::copy(u, u + inputs_, up_.begin());
            perturb(u, c, step, up_, nullptr);
            eval(up_.data(), rp_.data());
            for (const Entry& e : entries(c)) {
                const auto r = static_cast<std::size_t>(e.row);
                sink(e.row, e.col, (rp_[r] - r0[r]) / h_[static_cast<std::size_t>(e.input)]);
            }
        }
        return colours();
    }

    // Central differences: sink(row, col, (R(u + h) - R(u - h))_row / (2 h_col)). Returns the
    // number of eval calls (2 colours()).
    template <class Eval, class Step, class Sink>
    int central(const double* u, Eval&& eval, const Step& step, Sink&& sink) const {
        prepare();
        for (int c = 0; c < colours(); ++c) {
            std::copy(u, u + inputs_, up_.begin());
            std::copy(u, u + inputs_, um_.begin());
            perturb(u, c, step, up_, &um_);
            eval(up_.data(), rp_.data());
            eval(um_.data(), rm_.data());
            for (const Entry& e : entries(c)) {
                const auto r = static_cast<std::size_t>(e.row);
                sink(e.row, e.col,
                     (rp_[r] - rm_[r]) / (2.0 * h_[static_cast<std::size_t>(e.input)]));
            }
        }
        return 2 * colours();
    }

  private:
    ColouredJacobian() = default;
    void prepare() const {
        const auto ni = static_cast<std::size_t>(inputs_), no = static_cast<std::size_t>(outputs_);
        if (up_.size() != ni) {
            up_.resize(ni);
            um_.resize(ni);
            h_.assign(ni, 0.0);
            rp_.resize(no);
            rm_.resize(no);
        }
    }
    template <class Step>
    void perturb(const double* u, int c, const Step& step, std::vector<double>& up,
                 std::vector<double>* um) const {
        for (int k : perturbed(c)) {
            const auto i = static_cast<std::size_t>(k);
            double h = step(k, u[k]);
            up[i] += h;
            if constexpr (Step::representable) h = up[i] - u[k];
            if (um) (*um)[i] -= h;
            h_[i] = h;
        }
    }

    int inputs_ = 0, outputs_ = 0;
    std::vector<std::vector<int>> perturb_;
    std::vector<std::vector<Entry>> entries_;
    mutable std::vector<double> up_, um_, h_, rp_, rm_;  // scratch of forward() / central()
};

}  // namespace bedwave::continuum
