#include "core/format.hpp"

#include <cmath>

namespace bedwave {

std::string rounded(double x, int sig) {
    if (!std::isfinite(x)) return "n/a";
    return fmt::format("{:.{}g}", x, sig);
}

std::string with_error(double value, double sem) {
    if (!std::isfinite(value)) return "n/a";
    if (!(std::isfinite(sem) && sem > 0.0)) return rounded(value, 4) + " ± n/a";
    // An error at round-off (a flat profile's plateau: every sample the same number) would
    // round the value to its 16th digit: six digits and the error as it is.
    if (sem < 1e-9 * std::fabs(value)) return fmt::format("{:.6g} ± {:.1g}", value, sem);
    int lead = static_cast<int>(std::floor(std::log10(sem)));
    // The error rounded to its digits can gain a digit (0.0996 -> 0.10): decide on the rounded
    // error, so that 0.0996 keeps two digits like 0.10 does.
    double first = sem / std::pow(10.0, lead);  // in [1, 10)
    // 0.3 / 0.1 is 2.9999999999999996: compare with a relative margin.
    const auto two_digits = [](double f) { return f < 3.0 * (1.0 - 1e-12); };
    int digits = two_digits(first) ? 2 : 1;
    if (std::round(first * std::pow(10.0, digits - 1)) >= std::pow(10.0, digits)) {
        ++lead;
        first = sem / std::pow(10.0, lead);
        digits = two_digits(first) ? 2 : 1;
    }
    const int last = lead - (digits - 1);  // decimal position of the last kept digit
    // -0.0004 +- 0.003 is "0.000", not "-0.000".
    auto zero_signless = [](double x) { return x == 0.0 ? 0.0 : x; };
    if (last >= 0) {  // the error reaches the units: round both to 10^last, no decimals
        const double unit = std::pow(10.0, last);
        return fmt::format("{:.0f} ± {:.0f}", zero_signless(std::round(value / unit) * unit),
                           std::round(sem / unit) * unit);
    }
    const double unit = std::pow(10.0, last);
    return fmt::format("{:.{}f} ± {:.{}f}", zero_signless(std::round(value / unit) * unit), -last,
                       sem, -last);
}

}  // namespace bedwave
