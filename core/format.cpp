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
    const int lead = static_cast<int>(std::floor(std::log10(sem)));
    const double first = sem / std::pow(10.0, lead);  // in [1, 10)
    const int digits = first < 3.0 ? 2 : 1;
    const int decimals = std::max(0, digits - 1 - lead);
    return fmt::format("{:.{}f} ± {:.{}f}", value, decimals, sem, decimals);
}

}  // namespace bedwave
