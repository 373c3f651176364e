// The pair evaluator composed of one model per slot (normal, damping, tangential, cohesion;
// the slots of LAMMPS GRANULAR). It is the HOOMD-style evaluator the pair loop
// (Engine::compute_forces, dem/engine.cpp) is templated on: each combination of models is its
// own instantiation, so a scene without friction or cohesion compiles a loop without them.
//
// What a slot model provides (the files beside this one are the models; models.hpp lists
// them):
//   every model   kName, a constructor from ContactParams (the model copies what it needs)
//   normal        force(overlap), energy(overlap)
//   damping       force(f_elastic, overlap, vn) -> the normal contact force fc
//   tangential    kHistory, kTorque; contact(geometry, fc, dt, xi, out), open(xi), energy(xi)
//   cohesion      add(r, fn): adds its force along +n for any pair inside the cut-off
#pragma once

#include <cmath>
#include <string_view>

#include "dem/contact/pair.hpp"
#include "dem/contact_law.hpp"

namespace bedwave::dem {

// The names of the models of each slot (what a scene asked for, or what an engine runs).
struct ContactModels {
    std::string_view normal, damping, tangential, cohesion;
    bool operator==(const ContactModels&) const = default;
};

template <class Normal, class Damping, class Tangential, class Cohesion>
struct ContactEvaluator {
    static constexpr bool kHistory = Tangential::kHistory;  // pairs carry xi
    static constexpr bool kTorque = Tangential::kTorque;    // the step integrates rotation

    // The models by value: local copies the compiler can keep in registers.
    Normal normal;
    Damping damping;
    Tangential tangential;
    Cohesion cohesion;
    double dt;

    ContactEvaluator(const ContactParams& p, double step)
        : normal(p), damping(p), tangential(p), cohesion(p), dt(step) {}

    static constexpr ContactModels models() {
        return {Normal::kName, Damping::kName, Tangential::kName, Cohesion::kName};
    }

    // One pair i, j within the cut-off. Inputs: r = r_i - r_j (minimum image), its squared
    // length, relative velocity v_i - v_j (including the Lees-Edwards jump), the sum w_i + w_j
    // of angular velocities, and the tangential history xi of the pair (updated in place by the
    // tangential model; nullptr without history).
    inline PairResult operator()(double rx, double ry, double rz, double r2, double dvx, double dvy,
                                 double dvz, double wsx, double wsy, double wsz, double* xi) const {
        PairResult out{0, 0, 0, 0, 0, 0, 0, 0};
        const double r = std::sqrt(r2);
        const double inv_r = 1.0 / r;
        const PairGeometry g{rx * inv_r, ry * inv_r, rz * inv_r, r, dvx, dvy, dvz, wsx, wsy, wsz};
        const double overlap = 1.0 - r;
        out.overlap = overlap;
        double fn = 0.0;  // normal force magnitude along +n (repulsive positive)
        if (overlap > 0.0) {
            const double vn = dvx * g.nx + dvy * g.ny + dvz * g.nz;
            const double fc = damping.force(normal.force(overlap), overlap, vn);
            out.f_contact_normal = fc;
            fn = fc;
            tangential.contact(g, fc, dt, xi, out);
        } else {
            tangential.open(xi);
        }
        cohesion.add(r, fn);
        out.fx += fn * g.nx;
        out.fy += fn * g.ny;
        out.fz += fn * g.nz;
        return out;
    }
};

}  // namespace bedwave::dem
