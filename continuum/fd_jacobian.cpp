#include "continuum/fd_jacobian.hpp"

namespace bedwave::continuum {

ColouredJacobian ColouredJacobian::ring(const FiniteVolume1D& fv) {
    ColouredJacobian J;
    J.inputs_ = J.outputs_ = fv.size();
    int nc = 0;
    const std::vector<int> colour = fv.jacobian_colouring(&nc);
    J.perturb_.assign(static_cast<std::size_t>(nc), {});
    J.entries_.assign(static_cast<std::size_t>(nc), {});
    for (int k = 0; k < fv.size(); ++k)
        J.perturb_[static_cast<std::size_t>(colour[static_cast<std::size_t>(k)])].push_back(k);
    for (const auto& [row, col] : fv.jacobian_pattern()) {
        J.entries_[static_cast<std::size_t>(colour[static_cast<std::size_t>(col)])].push_back(
            {col, row, col});
    }
    return J;
}

ColouredJacobian ColouredJacobian::window(const FiniteVolume1D& fv, int first_ghost_cell,
                                          int owned) {
    const int nv = fv.nvar(), N = fv.cells(), sw = FiniteVolume1D::kGhost;
    const int ghosted = owned + 2 * sw;
    ColouredJacobian J;
    J.inputs_ = ghosted * nv;
    J.outputs_ = owned * nv;
    int nc = 0;
    const std::vector<int> colour = fv.jacobian_colouring(&nc);
    const auto gcell = [&](int k) { return ((first_ghost_cell + k) % N + N) % N; };
    // The ring's colouring is cell colour * nvar + variable.
    const auto colour_of = [&](int k, int a) {
        return colour[static_cast<std::size_t>(gcell(k) * nv + a)];
    };
    J.perturb_.assign(static_cast<std::size_t>(nc), {});
    J.entries_.assign(static_cast<std::size_t>(nc), {});
    for (int k = 0; k < ghosted; ++k) {
        for (int a = 0; a < nv; ++a)
            J.perturb_[static_cast<std::size_t>(colour_of(k, a))].push_back(k * nv + a);
    }
    for (int c = 0; c < nc; ++c) {
        const int a = c % nv;  // the variable of colour c
        for (int i = 0; i < owned; ++i) {
            for (int off = -sw; off <= sw; ++off) {
                const int k = i + sw + off;  // ghosted index of the column's cell
                if (colour_of(k, a) != c) continue;
                for (int b = 0; b < nv; ++b)
                    J.entries_[static_cast<std::size_t>(c)].push_back(
                        {k * nv + a, i * nv + b, gcell(k) * nv + a});
            }
        }
    }
    return J;
}

}  // namespace bedwave::continuum
