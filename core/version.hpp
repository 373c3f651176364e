// The build's version string: project version + git describe, fixed at configure time.
#pragma once

namespace bedwave {
const char* version();
}
