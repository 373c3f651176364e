// Fully periodic box with optional Lees-Edwards shear in y (SPEC 2.4, paper appendix):
// the periodic image above y = L_y is shifted by `offset` in x and moves with velocity
// shear_rate L_y in x, so that the mean flow is u_x = shear_rate (y - L_y/2).
#pragma once

#include <cmath>

#include "dem/state.hpp"

namespace bedwave::dem {

struct PeriodicBox {
    double lx = 10, ly = 10, lz = 18;
    double shear_rate = 0.0;
    double offset = 0.0;  // current image offset in x, in [0, L_x)

    BoxGeometry geometry() const { return BoxGeometry{{lx, ly, lz}, shear_rate, offset}; }
    double volume() const { return lx * ly * lz; }
    double jump() const { return shear_rate * ly; }  // velocity of the upper image in x

    // Minimum image of r = r_i - r_j in place. With Shear, crossing y also shifts x by the
    // offset and returns the image's velocity jump in x (to add to v_i - v_j); 0 otherwise.
    // Antisymmetric bit for bit (r -> -r gives -r and -jump), so pair forces are exactly
    // opposite and momentum is conserved to round-off.
    template <bool Shear>
    inline double minimum_image(double& dx, double& dy, double& dz) const {
        double dvx = 0.0;
        if constexpr (Shear) {
            if (dy > 0.5 * ly) {
                dy -= ly;
                dx -= offset;
                dvx = -jump();
            } else if (dy < -0.5 * ly) {
                dy += ly;
                dx += offset;
                dvx = jump();
            }
        } else {
            dy = nearest(dy, ly);
        }
        dx = nearest(dx, lx);
        dz = nearest(dz, lz);
        return dvx;
    }

    // Nearest image of a coordinate difference. Branches instead of nearbyint: without SSE4.1
    // (the x86-64 baseline) nearbyint is a library call, a third of the pair loop's time.
    // Positions are wrapped, so |d| < L (< 2L after a Lees-Edwards shift): two tests suffice
    // except after a blow-up, which the fallback covers. Exactly antisymmetric in d.
    static inline double nearest(double d, double l) {
        const double h = 0.5 * l;
        if (d > h) {
            d -= l;
            if (d > h) d -= l * std::nearbyint(d / l);
        } else if (d < -h) {
            d += l;
            if (d < -h) d -= l * std::nearbyint(d / l);
        }
        return d;
    }

    // Puts a particle back into [0, L) after a move; with shear, crossing y applies the
    // Lees-Edwards shift of position and velocity.
    [[gnu::always_inline]] inline void wrap(double& x, double& y, double& z, double& vx) const {
        if (y >= ly) {
            y -= ly;
            x -= offset;
            vx -= jump();
        } else if (y < 0.0) {
            y += ly;
            x += offset;
            vx += jump();
        }
        if (y >= ly || y < 0.0) y = into(y, ly);  // only after a blow-up
        x = into(x, lx);
        z = into(z, lz);
    }

    // Coordinate into [0, l): one subtraction in the common case (no library call).
    [[gnu::always_inline]] static inline double into(double c, double l) {
        if (c >= l) {
            c -= l;
        } else if (c < 0.0) {
            c += l;
        } else {
            return c;
        }
        if (c >= l || c < 0.0) c -= l * std::floor(c / l);  // far outside (Lees-Edwards, blow-up)
        if (c >= l) c -= l;  // floor of a tiny negative number rounds up to l
        return c;
    }

    // Mean-flow velocity in x at height y (0 without shear): subtracted to get the peculiar
    // velocity used by temperatures, kinetic stress and the drag.
    double mean_flow_x(double y) const { return shear_rate * (y - 0.5 * ly); }
};

}  // namespace bedwave::dem
