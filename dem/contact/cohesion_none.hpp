// Cohesion slot: none (Bo = 0 switches cohesion off entirely, SPEC 2.2: no extra neighbour
// range, no extra work).
#pragma once

#include <string_view>

#include "dem/contact_law.hpp"

namespace bedwave::dem {

struct NoCohesion {
    static constexpr std::string_view kName = "none";

    explicit NoCohesion(const ContactParams& /*p*/) {}

    void add(double /*r*/, double& /*fn*/) const {}
};

}  // namespace bedwave::dem
