#include "continuum/model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "core/errors.hpp"
#include "core/format.hpp"
#include "core/scene.hpp"

namespace bedwave::continuum {

TfmParams TfmParams::from_scene(const Scene& s) {
    TfmParams p;
    if (s.tfm.model == "ktgm") {
        p.model = TfmModel::Ktgm;
    } else if (s.tfm.model == "isothermal") {
        p.model = TfmModel::Isothermal;
    } else {
        throw InputError("tfm.model", s.tfm.model, "\"ktgm\" | \"isothermal\"");
    }
    p.T_iso = s.tfm.temperature;
    try {
        p.ktgm.g0 = closures::g0_model(s.tfm.g0).kind;
    } catch (const closures::DomainError&) {
        throw InputError("tfm.g0", s.tfm.g0, closures::g0_names());
    }
    p.ktgm.restitution = s.particles.restitution;
    p.ktgm.phi_max = s.tfm.phi_max;
    p.frictional = s.tfm.frictional;
    p.fric.phi_max = s.tfm.phi_max;
    p.fric.phi_min = s.tfm.frictional_phi_min;
    p.fric.Fr = s.tfm.frictional_fr;
    p.gas_production = s.tfm.gas_production;
    p.stokes = s.gas.stokes;
    p.phi_avg = s.box.phi_avg;
    p.length = s.box.size[2];
    p.gravity = s.box.gravity;
    p.validate();
    return p;
}

void TfmParams::validate() const {
    if (!(ktgm.restitution > 0.0 && ktgm.restitution <= 1.0)) {
        throw InputError("particles.restitution", shortest(ktgm.restitution), "(0, 1]");
    }
    if (!(ktgm.phi_max > 0.0 && ktgm.phi_max < 1.0)) {
        throw InputError("tfm.phi_max", shortest(ktgm.phi_max), "(0, 1)");
    }
    if (!(phi_avg > 0.0 && phi_avg < ktgm.phi_max)) {
        throw InputError("box.phi_avg", shortest(phi_avg),
                         "(0, tfm.phi_max = " + shortest(ktgm.phi_max) + ")");
    }
    if (!(stokes > 0.0) || !std::isfinite(stokes)) {
        throw InputError("gas.stokes", shortest(stokes), "> 0");
    }
    if (!(length > 0.0) || !std::isfinite(length)) {
        throw InputError("box.size", shortest(length), "L_z > 0");
    }
    if (!(gravity >= 0.0) || !std::isfinite(gravity)) {
        throw InputError("box.gravity", shortest(gravity), ">= 0");
    }
    if (model == TfmModel::Isothermal && !(T_iso > 0.0 && std::isfinite(T_iso))) {
        throw InputError("tfm.temperature", shortest(T_iso), "> 0 (isothermal model)");
    }
    if (correction) {
        // Not scene keys (set by the closed loop), hence the field names.
        const ClosureCorrection& c = *correction;
        if (!(c.eps > 0.0) || !std::isfinite(c.eps)) {
            throw InputError("correction.eps", shortest(c.eps), "> 0");
        }
        if (!(c.floor >= 0.0 && c.floor < 1.0)) {
            throw InputError("correction.floor", shortest(c.floor), "[0, 1)");
        }
        for (const RateCorrection* q : {&c.pressure, &c.shear, &c.bulk}) {
            if (!(q->scale > 0.0) || !std::isfinite(q->scale)) {
                throw InputError("correction.scale", shortest(q->scale), "> 0");
            }
        }
    }
    if (frictional && !(fric.phi_min < fric.phi_max)) {
        throw InputError("tfm.phi_max", shortest(fric.phi_max),
                         "> frictional phi_min = " + shortest(fric.phi_min));
    }
}

double sound_speed_squared(const TfmParams& p, double phi, double T) {
    using AD = Eigen::AutoDiffScalar<Eigen::Vector2d>;
    const AD a_phi(phi, 2, 0);
    const AD a_T(T, 2, 1);
    const AD ps = solid_pressure(p, a_phi, a_T);
    const double dp_dphi = ps.derivatives()[0];
    if (p.isothermal()) return std::max(dp_dphi, 0.0);
    const double dp_dT = ps.derivatives()[1];
    return std::max(dp_dphi + (2.0 / 3.0) * ps.value() * dp_dT / (phi * phi), 0.0);
}

double uniform_flux(const TfmParams& p, double phi) {
    return p.gravity * closures::uniform_superficial_velocity(phi, p.stokes);
}

void check_state(const TfmParams& p, double phi, double T, int cell) {
    if (!(phi > 0.0) || !std::isfinite(phi)) {
        throw closures::DomainError("phi = " + shortest(phi) + " <= 0 in cell " +
                                    std::to_string(cell));
    }
    if (phi >= p.ktgm.phi_max) {
        throw closures::DomainError("phi reached phi_max: phi = " + shortest(phi) +
                                    " >= phi_max = " + shortest(p.ktgm.phi_max) + " in cell " +
                                    std::to_string(cell));
    }
    if (!p.isothermal() && (!(T > 0.0) || !std::isfinite(T))) {
        throw closures::DomainError("granular temperature T = " + shortest(T) + " <= 0 in cell " +
                                    std::to_string(cell));
    }
}

}  // namespace bedwave::continuum
