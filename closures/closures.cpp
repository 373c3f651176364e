#include <cmath>
#include <limits>
#include <vector>

#include "closures/drag.hpp"
#include "closures/g0.hpp"
#include "closures/ktgm.hpp"
#include "closures/registry.hpp"

namespace bedwave::closures {

// The g0 registry. To add a model: a row here, an enumerator in G0Kind, a case in g0().
static const std::vector<G0Model> kG0Table = {
    {"carnahan-starling", G0Kind::CarnahanStarling, 0.63, false, "Carnahan & Starling (1969)"},
    {"bagnold", G0Kind::Bagnold, 0.63, true, "Bagnold (1954), as in the paper"},
    {"lun-savage", G0Kind::LunSavage, 0.63, true, "Lun & Savage (1986)"},
    {"ma-ahmadi", G0Kind::MaAhmadi, 0.64356, true, "Ma & Ahmadi (1986)"},
    {"torquato", G0Kind::Torquato, 0.63, true, "Torquato (1995)"},
};

const std::vector<G0Model>& g0_models() {
    return kG0Table;
}

std::string g0_names() {
    std::string s;
    for (const auto& m : kG0Table) {
        if (!s.empty()) s += ", ";
        s += m.name;
    }
    return s;
}

const G0Model& g0_model(std::string_view name) {
    for (const auto& m : kG0Table) {
        if (m.name == name) return m;
    }
    throw DomainError("unknown g0 model '" + std::string(name) + "' (allowed: " + g0_names() + ")");
}

// The drag registry. To add a law: a row here, an enumerator in DragKind, a case at the caller.
struct DragRow {
    std::string_view name;
    DragKind kind;
};
static const DragRow kDragTable[] = {{"wen-yu-stokes", DragKind::WenYuStokes},
                                     {"wen-yu", DragKind::WenYu}};

DragKind drag_kind(std::string_view name) {
    for (const auto& r : kDragTable) {
        if (r.name == name) return r.kind;
    }
    std::string allowed;
    for (const auto& n : drag_names()) allowed += (allowed.empty() ? "" : ", ") + n;
    throw DomainError("unknown drag law '" + std::string(name) + "' (allowed: " + allowed + ")");
}

std::vector<std::string> drag_names() {
    std::vector<std::string> v;
    for (const auto& r : kDragTable) v.emplace_back(r.name);
    return v;
}

void KtgmParams::validate() const {
    if (!(restitution >= 0.0 && restitution <= 1.0)) {
        throw DomainError("restitution = " + std::to_string(restitution) + " outside [0, 1]");
    }
    if (!(phi_max > 0.0 && phi_max < 1.0)) {
        throw DomainError("phi_max = " + std::to_string(phi_max) + " outside (0, 1)");
    }
}

ClosureValues evaluate_all(double phi, double T, const KtgmParams& p,
                           std::optional<double> stokes) {
    p.validate();
    if (!(T >= 0.0) || !std::isfinite(T)) {
        throw DomainError("temperature = " + std::to_string(T) + " must be finite and >= 0");
    }
    ClosureValues v;
    v.g0 = g0(p.g0, phi, p.phi_max);
    v.pressure = pressure(phi, T, p);
    v.bulk_viscosity = bulk_viscosity(phi, T, p);
    v.dissipation = dissipation(phi, T, p);
    v.shear_viscosity = shear_viscosity(phi, T, p);
    v.conductivity = conductivity(phi, T, p);
    if (stokes) {
        if (!(*stokes > 0.0)) {
            throw DomainError("stokes = " + std::to_string(*stokes) + " must be > 0");
        }
        v.drag_beta = beta_wen_yu_stokes(phi, *stokes);
    }
    return v;
}

MaskedValues evaluate_all_masked(double phi, double T, const KtgmParams& p,
                                 std::optional<double> stokes) {
    try {
        return {evaluate_all(phi, T, p, stokes), true};
    } catch (const DomainError&) {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        MaskedValues m;
        m.valid = false;
        m.values = {
            nan, nan, nan, nan, nan, nan, stokes ? std::optional<double>(nan) : std::nullopt};
        return m;
    }
}

}  // namespace bedwave::closures
