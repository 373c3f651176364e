// Tangential slot: the Cundall-Strack linear spring with history and the Coulomb cap (SPEC 2.1;
// LAMMPS gran/hooke/history, GRANULAR's `linear_history`). k_t = 2 k_n (1 - nu_P)/(2 - nu_P).
//
//   v_c = (v_i - v_j) - (r/2)(w_i + w_j) x n     relative velocity of the contact point
//   xi <- P_n (xi + v_t dt)                      accumulated, projected on the tangent plane
//   F_t = -k_t xi, and if |F_t| > mu |F_n|: xi, F_t rescaled to |F_t| = mu |F_n| (sliding)
//   tau_i = (r/2)(-n) x F_t
// F_n is the normal contact force (spring + dashpot, without cohesion). The history xi lives
// with the pair in the contact list and is dropped when the contact opens.
//
// A tangential model says whether pairs keep history (kHistory) and whether it makes torques
// (kTorque); contact() adds its force and torque to out for an overlapping pair, open() is
// called when the pair does not overlap.
#pragma once

#include <cmath>
#include <string_view>

#include "dem/contact/pair.hpp"
#include "dem/contact_law.hpp"

namespace bedwave::dem {

struct CundallStrackTangential {
    static constexpr std::string_view kName = "cundall-strack";
    static constexpr bool kHistory = true;
    static constexpr bool kTorque = true;
    double k_t;
    double mu;

    explicit CundallStrackTangential(const ContactParams& p) : k_t(p.k_t), mu(p.mu) {}

    // Overlapping pair with normal contact force fc: updates xi in place, writes the tangential
    // force and the torque on i into out (whose force is still zero).
    void contact(const PairGeometry& g, double fc, double dt, double* xi, PairResult& out) const {
        const double nx = g.nx, ny = g.ny, nz = g.nz;
        // Contact point midway, at -r/2 n from i; tangential part v_t = v_c - (v_c.n) n.
        const double h = 0.5 * g.r;
        const double cx = g.dvx - h * (g.wsy * nz - g.wsz * ny);
        const double cy = g.dvy - h * (g.wsz * nx - g.wsx * nz);
        const double cz = g.dvz - h * (g.wsx * ny - g.wsy * nx);
        const double cn = cx * nx + cy * ny + cz * nz;
        const double vtx = cx - cn * nx, vty = cy - cn * ny, vtz = cz - cn * nz;
        // Accumulate, then project onto the current tangent plane (as LAMMPS
        // gran/hooke/history), so xi stays tangential while the contact rotates.
        double x0 = xi[0] + vtx * dt, x1 = xi[1] + vty * dt, x2 = xi[2] + vtz * dt;
        const double xn = x0 * nx + x1 * ny + x2 * nz;
        x0 -= xn * nx;
        x1 -= xn * ny;
        x2 -= xn * nz;
        double ftx = -k_t * x0, fty = -k_t * x1, ftz = -k_t * x2;
        const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
        const double cap = mu * std::fabs(fc);  // Coulomb, contact force only
        if (ft2 > cap * cap) {
            // Sliding: rescale the spring so |F_t| = mu |F_n| (consistent cap).
            const double s = cap / std::sqrt(ft2);
            x0 *= s;
            x1 *= s;
            x2 *= s;
            ftx *= s;
            fty *= s;
            ftz *= s;
        }
        xi[0] = x0;
        xi[1] = x1;
        xi[2] = x2;
        out.fx = ftx;
        out.fy = fty;
        out.fz = ftz;
        out.tx = -h * (ny * ftz - nz * fty);
        out.ty = -h * (nz * ftx - nx * ftz);
        out.tz = -h * (nx * fty - ny * ftx);
    }
    // The contact opened: its history is dropped.
    void open(double* xi) const { xi[0] = xi[1] = xi[2] = 0.0; }
    // Spring energy (1/2) k_t |xi|^2.
    double energy(const double* xi) const {
        return 0.5 * k_t * (xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]);
    }
};

}  // namespace bedwave::dem
