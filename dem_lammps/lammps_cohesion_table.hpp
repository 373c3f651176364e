// The cohesion of SPEC 2.2 (dem/contact/cohesion_hamaker.hpp: F_c = Bo (pi/6) min(1, (delta/s)^2)
// at the gap s = r - 1, cut off at s_cut = 100 delta) as a LAMMPS `pair_style table linear N`
// file, overlaid on gran/hooke/history with `pair_style hybrid/overlay` by the LAMMPS backend.
//
// How LAMMPS uses the file (pair_table.cpp, 29 Sep 2021): a table is N points uniform in r^2
// from r_lo^2 to r_hi^2 (keyword `RSQ r_lo r_hi`); when the file has exactly the N points the
// pair style asks for, RSQ spacing and r_hi = the cut-off, LAMMPS takes the file's values as
// they are (its `match` case: no spline through them) and interpolates F/r linearly in r^2
// between neighbouring points. A pair closer than r_lo is a LAMMPS error ("Pair distance <
// table inner cutoff"); beyond r_hi there is no force, as in the native cut-off.
//
// The design here:
//  - one point exactly at the kink r = 1 + delta (the force is constant inside it, so the
//    linear interpolation is exact there, and the kink falls on a point, not inside an
//    interval);
//  - r^2 spacing h = kSpacingOverDelta * delta: linear interpolation of delta^2/s^2 has a
//    relative error of about (3/16) (h/s)^2, largest at s = delta: 7.5e-5 for 0.02;
//  - down to r_lo = 1 - kMaxOverlap (the constant part costs points too: N is about
//    2 kMaxOverlap / h, 2.6e5 at delta = 8e-6).
// max_relative_error() measures the interpolation error of exactly this table against the
// native law (a unit test asserts it is below 1e-4).
#pragma once

#include <string>

#include "dem/contact_law.hpp"

namespace bedwave::dem {

struct CohesionTable {
    // Overlap the table reaches (1 - r_lo). A pair overlapping more is a LAMMPS error, turned
    // into a RunError naming this limit: with k_n = 2e5 it is a contact force of 4000 particle
    // weights, far beyond the collisions of the paper's scenes.
    static constexpr double kMaxOverlap = 0.02;
    // r^2 spacing over delta (see above).
    static constexpr double kSpacingOverDelta = 0.02;
    // Refused above this (particles.min_separation too small for a table of sane size).
    static constexpr long long kMaxPoints = 4'000'000;

    double force_at_contact = 0.0;  // Bo pi/6
    double delta = 0.0;             // minimum separation
    double r_lo = 0.0, r_hi = 0.0;  // table range (centre distance); r_hi = 1 + s_cut
    long long points = 0;           // N of `pair_style table linear N` and of the file
    long long kink = 0;             // index of the point at r = 1 + delta

    // The table of a cohesive contact law (cp.cohesion() must be true). Throws InputError
    // naming particles.min_separation when it would need more than kMaxPoints points.
    static CohesionTable design(const ContactParams& cp);

    // r^2 of point i, as LAMMPS computes it from r_lo and r_hi read back from the file.
    double rsq(long long i) const;
    // The native cohesive force along +n at centre distance r (negative: attractive), from
    // dem/contact/cohesion_hamaker.hpp.
    double native_force(double r) const;
    // What LAMMPS's linear table gives at r (r_lo <= r < r_hi).
    double interpolated_force(double r) const;
    // max |interpolated - native| / |native| over `per_interval` samples in every interval.
    double max_relative_error(int per_interval) const;

    // Writes the table file (section `keyword`: N, RSQ r_lo r_hi, then "i r E F" per point,
    // E(r) = Int_r^r_hi F dr' so that F = -dE/dr). Returns false when the file cannot be written.
    bool write(const std::string& path, const std::string& keyword) const;
    // r_lo and r_hi as written to the file (17 significant digits: they read back exactly).
    std::string range_text() const;
};

}  // namespace bedwave::dem
