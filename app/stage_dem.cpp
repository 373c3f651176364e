#include "app/stage_impl.hpp"
#include "core/errors.hpp"

namespace bedwave::app {
void stage_dem(StageContext&) { throw RunError("NOT IMPLEMENTED YET: dem stage being wired"); }
}  // namespace bedwave::app
