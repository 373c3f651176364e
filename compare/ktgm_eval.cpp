#include "compare/ktgm_eval.hpp"

#include <limits>

#include "closures/registry.hpp"

namespace bedwave::compare {

KtgmPrediction evaluate_ktgm(const Branch& b, const std::string& g0_model, double restitution,
                             std::optional<double> phi_max) {
    const auto& model = closures::g0_model(g0_model);
    closures::KtgmParams params;
    params.restitution = restitution;
    params.g0 = model.kind;
    params.phi_max = phi_max.value_or(model.phi_max_default);
    params.validate();

    KtgmPrediction k;
    k.g0_model = g0_model;
    k.phi_max = params.phi_max;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double e1 = 1.0 + restitution;
    for (std::size_t i = 0; i < b.size(); ++i) {
        const double phi = b.phi[i];
        closures::MaskedValues m;
        if (phi >= params.phi_max) {
            m.valid = false;
            m.values = {nan, nan, nan, nan, nan, nan, std::nullopt};
        } else {
            m = closures::evaluate_all_masked(phi, b.T[i], params);
        }
        k.valid.push_back(m.valid ? 1 : 0);
        k.g0.push_back(m.values.g0);
        k.pressure.push_back(m.values.pressure);
        k.shear_viscosity.push_back(m.values.shear_viscosity);
        k.bulk_viscosity.push_back(m.values.bulk_viscosity);
        k.eos_factor.push_back(1.0 + 2.0 * e1 * phi * m.values.g0);
        k.eos_factor_measured.push_back(1.0 + 2.0 * e1 * phi * b.g_contact[i]);
        k.eos_factor_measured_std.push_back(2.0 * e1 * phi * b.g_contact_std[i]);
    }
    return k;
}

}  // namespace bedwave::compare
