// Radial distribution function at contact, g0(phi): the models of SPEC section 3.
//
// How to add a model: add an enumerator to G0Kind, a case to g0() below, and a row to the
// registry table kG0Table in g0.cpp (name, default phi_max, whether it diverges).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "closures/scalar.hpp"

namespace bedwave::closures {

enum class G0Kind { CarnahanStarling, Bagnold, LunSavage, MaAhmadi, Torquato };

struct G0Model {
    std::string_view name;
    G0Kind kind;
    double phi_max_default;  // used when the caller gives none
    bool diverges;           // refuses phi >= phi_max
    std::string_view source;
};

// Registry: every model by name. Throws DomainError listing the names for an unknown one.
const G0Model& g0_model(std::string_view name);
const std::vector<G0Model>& g0_models();
std::string g0_names();  // "carnahan-starling, bagnold, ..." for error messages

inline constexpr double kTorquatoPhiFreeze = 0.49;

// g0 of the given model. phi_max is the packing limit of the diverging forms (ignored by
// Carnahan-Starling). Throws DomainError for phi < 0, phi >= 1, or phi >= phi_max where the
// form diverges: it never returns inf or NaN.
template <class S>
S g0(G0Kind kind, const S& phi, double phi_max) {
    using std::pow;
    const double p = value_of(phi);
    if (!(p >= 0.0) || p >= 1.0) {
        throw DomainError("g0: phi = " + std::to_string(p) + " outside [0, 1)");
    }
    auto refuse_at_max = [&] {
        if (p >= phi_max) {
            throw DomainError("g0: phi = " + std::to_string(p) + " >= phi_max = " +
                              std::to_string(phi_max) + " (the form diverges there)");
        }
    };
    switch (kind) {
        case G0Kind::CarnahanStarling: {
            // Carnahan & Starling (1969): (2 - phi) / (2 (1 - phi)^3). Valid below freezing
            // (~0.49); finite up to phi = 1, so it does not bound phi by itself.
            const S one_m = 1.0 - phi;
            return (2.0 - phi) / (2.0 * one_m * one_m * one_m);
        }
        case G0Kind::Bagnold: {
            // Bagnold (1954) form used in the paper: 1 / (1 - (phi/phi_max)^(1/3)).
            refuse_at_max();
            if (p == 0.0) return S(1.0) + 0.0 * phi;
            return 1.0 / (1.0 - pow(phi / phi_max, 1.0 / 3.0));
        }
        case G0Kind::LunSavage: {
            // Lun & Savage (1986): (1 - phi/phi_max)^(-2.5 phi_max).
            refuse_at_max();
            return pow(1.0 - phi / phi_max, -2.5 * phi_max);
        }
        case G0Kind::MaAhmadi: {
            // Ma & Ahmadi (1986): (1 + 2.5 phi + 4.5904 phi^2 + 4.515439 phi^3)
            //                      / (1 - (phi/phi_max)^3)^0.678021, phi_max = 0.64356.
            refuse_at_max();
            const S x = phi / phi_max;
            return (1.0 + phi * (2.5 + phi * (4.5904 + phi * 4.515439))) /
                   pow(1.0 - x * x * x, 0.678021);
        }
        case G0Kind::Torquato: {
            // Torquato (1995): Carnahan-Starling below the freezing point phi_f = 0.49,
            // g0_CS(phi_f) (phi_max - phi_f) / (phi_max - phi) above (continuous at phi_f).
            refuse_at_max();  // also below the freezing point when phi_max <= 0.49
            if (p < kTorquatoPhiFreeze) return g0(G0Kind::CarnahanStarling, phi, phi_max);
            const double pf = kTorquatoPhiFreeze;
            const double gf = (2.0 - pf) / (2.0 * (1.0 - pf) * (1.0 - pf) * (1.0 - pf));
            return gf * (phi_max - pf) / (phi_max - phi);
        }
    }
    throw DomainError("g0: unknown model kind");
}

}  // namespace bedwave::closures
