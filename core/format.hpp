// Numbers as text, for error messages, printed values and report tables: one place, on libfmt.
#pragma once

#include <string>

#include <fmt/format.h>

namespace bedwave {

// The shortest decimal form that reads back to the same double: 0.062 -> "0.062", 0.25 ->
// "0.25", 0.06199999999999999 stays (it is another double), 2e5 -> "200000", 1e-7 -> "1e-07",
// NaN -> "nan", inf -> "inf". Integers print as integers.
inline std::string shortest(double x) { return fmt::format("{}", x); }

// Rounded to `sig` significant digits for display (printf %g style: 0.4123, 1.235e+05), "n/a"
// for NaN and +-inf (a missing measurement). Only for tables read by people, never for values
// that are read back.
std::string rounded(double x, int sig);

}  // namespace bedwave
