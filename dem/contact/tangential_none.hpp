// Tangential slot: none (mu = 0 switches the tangential law off entirely, SPEC 2.1): no force,
// no torque, no history, so the pair loop keeps no xi and integrates no rotation.
#pragma once

#include <string_view>

#include "dem/contact/pair.hpp"
#include "dem/contact_law.hpp"

namespace bedwave::dem {

struct NoTangential {
    static constexpr std::string_view kName = "none";
    static constexpr bool kHistory = false;  // the contact list stores no xi
    static constexpr bool kTorque = false;   // the step integrates no angular velocity

    explicit NoTangential(const ContactParams& /*p*/) {}

    void contact(const PairGeometry&, double /*fc*/, double /*dt*/, double* /*xi*/,
                 PairResult& /*out*/) const {}
    void open(double* /*xi*/) const {}
    double energy(const double* /*xi*/) const { return 0.0; }
};

}  // namespace bedwave::dem
