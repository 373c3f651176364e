// A picture of one particle snapshot beside the averaged profiles, like the paper's Fig.
// raytraced: the box seen from the side (orthographic along +y), every sphere shaded
// (Lambert + Blinn-Phong highlight from one light) and coloured by its vertical velocity u_z
// on a blue-white-red scale symmetric about 0, with the co-travelling phi and u_z profiles of
// /dem/profiles on the same height axis.
//
// This is per-pixel shading of depth-sorted spheres (a z-buffer of exact sphere surfaces), not
// a ray tracer: no shadows or reflections. It is exact for what an orthographic view of
// opaque spheres shows, and needs nothing beyond gnuplot, which turns the RGB buffer into the
// SVG (PNG inlined) and PNG.
//
// Input: RUN/particles.h5 (dem.particle_snapshot_interval > 0; layout in dem/snapshots.hpp)
// and, when present, RUN/results.h5 (/dem/profiles/{z,phi,u_z}; /dem/timeseries/{t,phase} and
// /dem/wave/wavelength to shift the snapshot into the wave frame: z -> z + theta lambda / 2 pi,
// the SPEC 2.6 co-travelling coordinate, so the void in the picture sits where the profile
// has it).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace bedwave::report {

// Orthographic view along +y of spheres of diameter 1 in a box [0, Lx) x [0, Ly) x [0, Lz),
// periodic in x and z (copies across the edges are drawn). Image: width = Lx ppd, height =
// Lz ppd, row 0 at z = 0 (bottom), 3 bytes per pixel; background white.
struct SphereImage {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;
    std::array<std::uint8_t, 3> at(int col, int row) const {
        const auto i = 3 * (static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
                            static_cast<std::size_t>(col));
        return {rgb[i], rgb[i + 1], rgb[i + 2]};
    }
};

// Colour of u on the diverging scale [-umax, umax]: blue (-) -> white (0) -> red (+).
std::array<double, 3> diverging_colour(double u, double umax);

// pos: N x 3 row-major; colour_value: N values mapped with diverging_colour(., cmax).
SphereImage render_spheres(const std::vector<double>& pos, const std::vector<double>& colour_value,
                           double cmax, const std::array<double, 3>& box, int pixels_per_diameter);

struct SnapshotPictureOptions {
    int frame = -1;  // index into /frames (-1: the last frame)
    int pixels_per_diameter = 24;
    std::string name = "snapshot";  // figure files figdir/<name>.{rgb,gp,svg,png}
    bool png = true;
};

struct SnapshotPictureResult {
    bool drawn = false;
    std::string note;  // why not drawn, or what was drawn
    double time = 0.0;
    std::size_t particles = 0;
    double shift = 0.0;  // wave-frame shift applied to z (0: lab frame)
    double umax = 0.0;   // colour scale
};

// Draws the picture of run_dir's snapshot into figdir. Never throws for a missing input
// (drawn = false with the reason); throws RunError for an unreadable file.
SnapshotPictureResult draw_snapshot_picture(const std::string& run_dir, const std::string& figdir,
                                            const SnapshotPictureOptions& options = {});

}  // namespace bedwave::report
