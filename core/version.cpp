#include "core/version.hpp"

#ifndef BEDWAVE_VERSION
#define BEDWAVE_VERSION "unknown"
#endif

namespace bedwave {
const char* version() {
    return BEDWAVE_VERSION;
}
}  // namespace bedwave
