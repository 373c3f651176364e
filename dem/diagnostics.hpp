// Box diagnostics shared by every DEM backend (dem/backend.hpp): the box statistics of the run
// driver's time series (temperature, kinetic energy, stress and pressure with the virial) and
// the blow-up report with its message. One definition, so the native engine and the LAMMPS
// backend cannot drift apart (STYLE.md, "one fact, one place").
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dem/periodic_box.hpp"
#include "dem/state.hpp"

namespace bedwave::dem {

// Box-wide quantities at the current step.
struct BoxStats {
    double kinetic_energy = 0.0;  // translational + rotational, lab frame
    double kinetic_translational = 0.0;
    double temperature = 0.0;          // (1/3N) Sum |v~ - <v~>|^2, v~ peculiar velocity
    double pressure = 0.0;             // Tr(sigma)/3, kinetic + contact (needs a collect step)
    std::array<double, 9> stress{};    // sigma_ab, compression positive (needs a collect step)
    double potential_energy = 0.0;     // springs (needs a collect step)
    std::array<double, 3> momentum{};  // Sum m v
};

// The contact part of the virial, Sum over pairs of l_a f_b (before the 1/V), in pair order.
std::array<double, 9> pair_virial(const std::vector<PairForce>& pairs);

// The statistics of a state: v~ = v - mean shear flow of box (Lees-Edwards; 0 in a plain box),
// temperature about the box mean of v~, kinetic energy in the lab frame, and
// sigma = (Sum m c c + virial) / V with c = v~ - <v~>. virial and potential_energy are those of
// the same configuration (the engine sums them in its pair loop, the LAMMPS backend from the
// gathered pair forces by pair_virial).
BoxStats box_stats(const ParticleState& s, const PeriodicBox& box,
                   const std::array<double, 9>& virial, double potential_energy);

// What a blow-up check found. The native engine checks every step inside its step loop; a
// backend that cannot (LAMMPS) scans the state it gathers at each snapshot (find_blow_up).
struct BlowUp {
    enum class Cause {
        Speed,    // |v| dt > 0.1 d_p, or a non-finite velocity (speed not finite)
        Overlap,  // a pair overlapping by more than 0.5 d_p
        PhiOne,   // the coarse-grained volume fraction reached 1 at a particle
        Unknown,
    };
    Cause cause = Cause::Unknown;
    long long step = 0;  // the step the check belongs to
    double t = 0.0;      // the time the run had reached when it was found
    double dt = 0.0;
    std::size_t particle = 0;  // Speed: the particle and its speed
    double speed = 0.0;
    std::uint32_t i = 0, j = 0;  // Overlap: the pair and its overlap (d_p)
    double overlap = 0.0;
    std::string
        source;  // "" (checked every step), or who checked, e.g. "LAMMPS backend, at a snapshot"
};

// "DEM blow-up at step S (t = .., dt = ..): <particle or pair> ...; likely cause: ...".
std::string blow_up_message(const BlowUp& b);
[[noreturn]] void throw_blow_up(const BlowUp& b);  // RunError(blow_up_message(b))

// Scans a state and its pair forces: the first particle moving more than 0.1 d_p per step (or
// with a non-finite velocity), else the pair overlapping most if by more than 0.5 d_p, else
// phi_reached_one. nullopt when none; step, t and dt label the report.
std::optional<BlowUp> find_blow_up(const ParticleState& s, const std::vector<PairForce>& pairs,
                                   bool phi_reached_one, long long step, double t, double dt);

}  // namespace bedwave::dem
