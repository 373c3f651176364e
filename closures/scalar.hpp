// Scalar helpers so every closure can be templated on the number type: double for evaluation,
// Eigen::AutoDiffScalar (or any type with value()) for Jacobians and linear stability.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace bedwave::closures {

// Plain value of a scalar: the number itself for arithmetic types, .value() for AD types.
template <class S>
double value_of(const S& x) {
    if constexpr (std::is_arithmetic_v<S>) {
        return static_cast<double>(x);
    } else {
        return value_of(x.value());
    }
}

// Thrown when a closure is evaluated outside its domain (e.g. phi >= phi_max for a diverging
// g0). closures/ depends on nothing else in bedwave, so it has its own error type.
class DomainError : public std::domain_error {
  public:
    using std::domain_error::domain_error;
};

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace bedwave::closures
