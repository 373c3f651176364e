#include "app/stage_impl.hpp"
#include "core/errors.hpp"

namespace bedwave::app {
void stage_tfm(StageContext&) { throw RunError("NOT IMPLEMENTED YET: tfm stage being wired"); }
void stage_stability(StageContext&) {
    throw RunError("NOT IMPLEMENTED YET: stability stage being wired");
}
void stage_continuation(StageContext&) {
    throw RunError("NOT IMPLEMENTED YET: continuation stage being wired");
}
}  // namespace bedwave::app
