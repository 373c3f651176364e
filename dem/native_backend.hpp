// The native engine (dem/engine.hpp) as a DEM backend (dem/backend.hpp) for the run driver:
// stepping in pieces of at most 1000 steps (so a stop signal is seen within 1000 steps), the
// blow-up checks of every step inside Engine::step, bit-exact checkpoints (Engine::save).
#pragma once

#include "core/scene.hpp"
#include "dem/backend.hpp"
#include "dem/engine.hpp"

namespace bedwave::dem {

class NativeBackend final : public Backend {
  public:
    NativeBackend(const Scene& scene, int realization) : eng_(scene, realization) {}

    const Engine& engine() const { return eng_; }

    double dt() const override { return eng_.dt(); }
    double t_collision() const override { return eng_.contact().t_collision; }
    long long steps_done() const override { return eng_.steps_done(); }
    void advance(long long n, bool collect, bool pairs) override { eng_.step(n, collect, pairs); }
    long long max_advance() const override { return 1000; }
    bool resumable_now() const override { return eng_.between_gas_cycles(); }

    const ParticleState& state() const override { return eng_.state(); }
    const std::vector<PairForce>& pair_forces() const override { return eng_.pair_forces(); }
    const PeriodicBox& box() const override { return eng_.box(); }
    std::array<double, 9> virial() const override { return eng_.virial(); }
    double potential_energy() const override { return eng_.potential_energy(); }
    double superficial_velocity() const override { return eng_.superficial_velocity(); }
    double superficial_velocity_grid() const override { return eng_.superficial_velocity_grid(); }

    bool checkpoints_supported() const override { return true; }
    const char* name() const override { return "native"; }
    int threads() const override { return eng_.threads(); }
    void save(Checkpoint& c) const override;
    void restore(const Checkpoint& c) override;

  private:
    Engine eng_;
};

}  // namespace bedwave::dem
