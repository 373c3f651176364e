// WaveObserver: the SnapshotSink gluing the coarse graining to the wave frame (observers.hpp).
#include "dem/observers.hpp"

#include "dem/observers_bytes.hpp"

#include <cmath>

namespace bedwave::dem {

namespace {
constexpr std::uint32_t observer_magic = 0x424f4231;  // "BOB1"
}

BoxGeometry box_geometry_for(const Scene& scene) {
    BoxGeometry b;
    b.L = scene.box.size;
    b.shear_rate = scene.box.shear_rate;
    return b;
}

WaveOptions wave_options_for(const Scene& scene) {
    WaveOptions o;
    o.snapshot_interval = scene.dem.snapshot_interval;
    return o;
}

WaveObserver::WaveObserver(const Scene& scene, int realization)
    : WaveObserver(scene, realization, wave_options_for(scene)) {}

WaveObserver::WaveObserver(const Scene& scene, int realization, const WaveOptions& options)
    : realization_(realization),
      samples_(scene.coarse.samples_per_snapshot),
      target_(scene.dem.target_error * std::sqrt(static_cast<double>(scene.dem.realizations))),
      grainer_(scene.coarse, box_geometry_for(scene)),
      analyzer_(grainer_.grid(), grainer_.mask(), [&] {
          WaveOptions o = options;
          o.rdf = grainer_.settings().rdf_params;
          return o;
      }()) {}

void WaveObserver::on_snapshot(Phase phase, double t, const ParticleState& state,
                               const BoxGeometry& box, const std::vector<PairForce>* pairs) {
    last_ = grainer_.compute(state, box, pairs);
    analyzer_.add(phase, t, last_);
}

void WaveObserver::on_sample(double t, const ParticleState& state, const BoxGeometry& box,
                             const std::vector<PairForce>* pairs) {
    analyzer_.add_sample(t, grainer_.compute(state, box, pairs));
}

bool WaveObserver::spinup_complete(double /*t*/) {
    return analyzer_.spinup_complete();
}

bool WaveObserver::averaging_complete(double /*t*/) {
    return averaging_target_met(analyzer_.result(), target_);
}

std::vector<std::uint8_t> WaveObserver::save_state() const {
    ByteWriter w;
    w.put(observer_magic);
    w.put<std::int32_t>(realization_);
    w.put_bytes(analyzer_.save_state());
    return w.take();
}

void WaveObserver::restore_state(const std::vector<std::uint8_t>& bytes) {
    ByteReader r(bytes, "wave observer");
    if (r.get<std::uint32_t>() != observer_magic || r.get<std::int32_t>() != realization_) r.fail();
    const auto inner = r.get_vector<std::uint8_t>();
    if (!r.done()) r.fail();
    analyzer_.restore_state(inner);
}

WaveResult combine_realizations(const std::vector<const WaveObserver*>& observers,
                                const CombineOptions& options) {
    std::vector<const WaveAnalyzer*> a;
    a.reserve(observers.size());
    for (const auto* o : observers) a.push_back(&o->analyzer());
    return combine_wave_results(a, options);
}

}  // namespace bedwave::dem
