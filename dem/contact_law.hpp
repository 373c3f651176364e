// Pair interaction of two equal soft spheres (diameter 1, mass pi/6): Hookean normal
// spring-dashpot with a Cundall-Strack tangential spring and Coulomb cap (SPEC 2.1, paper eq.
// [normal]) plus van der Waals cohesion with a minimum separation (SPEC 2.2).
//
// ContactParams holds the derived constants (computed and checked once, derive()); the
// evaluator ContactEvaluator<Friction, Cohesion> is the HOOMD-style pair evaluator the pair loop
// (Engine::compute_forces, dem/engine.cpp) is templated on, so a scene without friction or
// cohesion compiles a loop without them.
#pragma once

#include <cmath>

#include "core/contact_formulas.hpp"
#include "core/scene.hpp"

namespace bedwave::dem {

// The constants and formulas are defined once in core/contact_formulas.hpp (the scene's
// [derived] values use them too).
using contact::kInertia;
using contact::kMass;
using contact::kPi;
using contact::kReducedMass;

struct ContactParams {
    double k_n = 0.0;
    double gamma_n = 0.0;  // 2 sqrt(m* k_n)(-ln e)/sqrt(pi^2 + ln^2 e)
    double k_t = 0.0;      // 2 k_n (1 - nu_P)/(2 - nu_P)
    double mu = 0.0;
    bool clamp_normal = false;
    double cohesion_force = 0.0;  // Bo pi/6: force at (and inside) the minimum separation
    double delta = 0.0;           // minimum separation
    double s_cut = 0.0;           // cohesion cut-off gap, 100 delta (0 without cohesion)
    double t_collision = 0.0;     // pi/omega_d, the true contact duration of the linear law

    bool friction() const { return mu > 0.0; }
    bool cohesion() const { return cohesion_force > 0.0; }
    // Interaction range between centres: contact (1) or the cohesion cut-off (1 + s_cut).
    double cutoff() const { return 1.0 + s_cut; }

    // Range-checks the particle section (InputError naming the key) and precomputes.
    static ContactParams derive(const ParticlesConfig& p);
};

using contact::collision_time;           // t_c = pi/omega_d (SPEC 2.1)
using contact::damping_for_restitution;  // gamma_n for restitution e (SPEC 2.1)

// What the evaluator returns for one pair: the force on i (on j it is the negative), the
// torque on i (equal on j for equal spheres) and the overlap (for blow-up detection).
struct PairResult {
    double fx, fy, fz;
    double tx, ty, tz;
    double overlap;
    double f_contact_normal;  // signed normal contact force (spring + dashpot), for energies
};

// Evaluator for one pair i, j within the cut-off. Inputs: r = r_i - r_j (minimum image), its
// squared length, relative velocity v_i - v_j (including the Lees-Edwards jump), the sum
// w_i + w_j of angular velocities, and the tangential history xi of the pair (updated in place:
// incremented, projected, capped, or zeroed when the contact opens). dt is the step.
template <bool Friction, bool Cohesion>
struct ContactEvaluator {
    ContactParams p;  // by value: a local copy the compiler can keep in registers
    double dt;

    inline PairResult operator()(double rx, double ry, double rz, double r2, double dvx, double dvy,
                                 double dvz, double wsx, double wsy, double wsz, double* xi) const {
        PairResult out{0, 0, 0, 0, 0, 0, 0, 0};
        const double r = std::sqrt(r2);
        const double inv_r = 1.0 / r;
        const double nx = rx * inv_r, ny = ry * inv_r, nz = rz * inv_r;
        const double overlap = 1.0 - r;
        out.overlap = overlap;
        double fn = 0.0;  // normal force magnitude along +n (repulsive positive)
        if (overlap > 0.0) {
            const double vn = dvx * nx + dvy * ny + dvz * nz;
            double fc = p.k_n * overlap - p.gamma_n * vn;
            if (p.clamp_normal && fc < 0.0) fc = 0.0;
            out.f_contact_normal = fc;
            fn = fc;
            if constexpr (Friction) {
                // Relative velocity of the contact point (midway, at -r/2 n from i):
                // v_c = (v_i - v_j) - (r/2)(w_i + w_j) x n; tangential part v_t = v_c - (v_c.n) n.
                const double h = 0.5 * r;
                const double cx = dvx - h * (wsy * nz - wsz * ny);
                const double cy = dvy - h * (wsz * nx - wsx * nz);
                const double cz = dvz - h * (wsx * ny - wsy * nx);
                const double cn = cx * nx + cy * ny + cz * nz;
                const double vtx = cx - cn * nx, vty = cy - cn * ny, vtz = cz - cn * nz;
                // Accumulate, then project onto the current tangent plane (as LAMMPS
                // gran/hooke/history), so xi stays tangential while the contact rotates.
                double x0 = xi[0] + vtx * dt, x1 = xi[1] + vty * dt, x2 = xi[2] + vtz * dt;
                const double xn = x0 * nx + x1 * ny + x2 * nz;
                x0 -= xn * nx;
                x1 -= xn * ny;
                x2 -= xn * nz;
                double ftx = -p.k_t * x0, fty = -p.k_t * x1, ftz = -p.k_t * x2;
                const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
                const double cap = p.mu * std::fabs(fc);  // Coulomb, contact force only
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
                // tau_i = (r/2)(-n) x F_t.
                out.tx = -h * (ny * ftz - nz * fty);
                out.ty = -h * (nz * ftx - nx * ftz);
                out.tz = -h * (nx * fty - ny * ftx);
            }
        } else if constexpr (Friction) {
            // The contact opened: its history is dropped.
            xi[0] = xi[1] = xi[2] = 0.0;
        }
        if constexpr (Cohesion) {
            // F_c = Bo (pi/6) min(1, (delta/s)^2) along -n; the caller cut it off at s_cut.
            const double s = r - 1.0;
            double fcoh = p.cohesion_force;
            if (s > p.delta) {
                const double q = p.delta / s;
                fcoh *= q * q;
            }
            fn -= fcoh;
        }
        out.fx += fn * nx;
        out.fy += fn * ny;
        out.fz += fn * nz;
        return out;
    }
};

}  // namespace bedwave::dem
