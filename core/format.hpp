// Numbers as text, for error messages, printed values and report tables: one place, on libfmt.
#pragma once

#include <string>

#include <fmt/format.h>

namespace bedwave {

// The shortest decimal form that reads back to the same double: 0.062 -> "0.062", 0.25 ->
// "0.25", 0.06199999999999999 stays (it is another double), 2e5 -> "200000", 1e-7 -> "1e-07",
// NaN -> "nan", inf -> "inf". Integers print as integers.
inline std::string shortest(double x) {
    return fmt::format("{}", x);
}

// Rounded to `sig` significant digits for display (printf %g style: 0.4123, 1.235e+05), "n/a"
// for NaN and +-inf (a missing measurement). Only for tables read by people, never for values
// that are read back.
std::string rounded(double x, int sig);

// A value with its standard error, the value rounded to the error's last digit: the error to
// two significant digits when they start with 1 or 2, else one (0.40654 +- 0.00306 ->
// "0.407 ± 0.003", 0.61056 +- 0.00146 -> "0.6106 ± 0.0015"). An error of 10 or more rounds the
// value to tens, hundreds, ... (12345 +- 340 -> "12300 ± 300"); an error that rounds up a
// digit is judged after rounding (0.0996 -> "± 0.10"). A missing error (NaN, 0) prints the
// value to 4 significant digits and "± n/a"; an error below 1e-9 of the value (round-off) prints
// the value to 6 and the error to one ("0.440114 ± 5e-16"). The one helper for every "value ±
// error" text.
std::string with_error(double value, double sem);

}  // namespace bedwave
