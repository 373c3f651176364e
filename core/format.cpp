#include "core/format.hpp"

#include <cmath>

namespace bedwave {

std::string rounded(double x, int sig) {
    if (!std::isfinite(x)) return "n/a";
    return fmt::format("{:.{}g}", x, sig);
}

}  // namespace bedwave
