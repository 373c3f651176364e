// Particle snapshots for visualisation: positions, velocities, angular velocities and the
// per-particle contact count of a frame, appended to one HDF5 file (through core/h5.hpp),
// with an XDMF index next to it so ParaView (or VisIt) opens the frames as a time series of
// point clouds (File > Open > <stem>.xdmf, "Xdmf3 Reader", then a Glyph filter, sphere of
// diameter 1).
//
// Layout of <stem>.h5:  /frames/<000000>/{position (N x 3), velocity (N x 3),
// angular_velocity (N x 3), contacts (N, int)} with attribute "time"; "/" carries the box
// edges. The XDMF is rewritten after every frame, so it is valid even if a run dies.
// Restart: construct with resume = true (the file is opened, not truncated), then
// restore_state() with the checkpointed bytes; frames written after the checkpoint are then
// overwritten by the resumed run.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dem/state.hpp"

namespace bedwave {
class H5Out;
}

namespace bedwave::dem {

// Touching neighbours of every particle: from the pair list when given (PairForce::touching),
// otherwise by an own neighbour search (centre distance < 1).
std::vector<int> contact_counts(const ParticleState& s, const BoxGeometry& box,
                                const std::vector<PairForce>* pairs);

class ParticleSnapshotWriter {
  public:
    // stem: path without extension; writes stem.h5 and stem.xdmf (created or truncated, or
    // with resume = true opened for a restart, see restore_state()).
    explicit ParticleSnapshotWriter(std::string stem, bool resume = false);
    ~ParticleSnapshotWriter();
    ParticleSnapshotWriter(const ParticleSnapshotWriter&) = delete;
    ParticleSnapshotWriter& operator=(const ParticleSnapshotWriter&) = delete;

    void write(double t, const ParticleState& s, const BoxGeometry& box,
               const std::vector<PairForce>* pairs);
    std::size_t frames() const { return times_.size(); }
    std::string h5_path() const { return stem_ + ".h5"; }
    std::string xdmf_path() const { return stem_ + ".xdmf"; }

    std::vector<std::uint8_t> save_state() const;
    void restore_state(const std::vector<std::uint8_t>& bytes);

  private:
    void write_xdmf() const;
    std::string stem_;
    std::unique_ptr<H5Out> h5_;
    std::vector<double> times_;
    std::vector<std::uint64_t> sizes_;  // particles per frame
};

}  // namespace bedwave::dem
