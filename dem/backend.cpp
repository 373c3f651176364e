#include "dem/backend.hpp"

#include "core/errors.hpp"
#include "dem/checkpoint.hpp"
#include "dem/native_backend.hpp"

namespace bedwave::dem {

void Backend::save(Checkpoint& /*c*/) const {
    throw RunError("this DEM backend writes no checkpoints");
}

void Backend::restore(const Checkpoint& /*c*/) {
    throw RunError("this DEM backend cannot resume from a checkpoint");
}

void NativeBackend::save(Checkpoint& c) const {
    c.engine = eng_.save();
}

void NativeBackend::restore(const Checkpoint& c) {
    eng_.restore(c.engine);
}

}  // namespace bedwave::dem
