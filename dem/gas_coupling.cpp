#include "dem/gas_coupling.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/errors.hpp"
#include "core/format.hpp"
#include "dem/contact_law.hpp"

namespace bedwave::dem {

void GasCoupling::configure(const Scene& scene, const PeriodicBox& box, std::size_t particles,
                            int threads, int slots) {
    if (slots <= 0) slots = threads;
    const auto& g = scene.gas;
    const auto& d = scene.dem;
    if (!(g.stokes > 0.0))
        throw InputError("gas.stokes", shortest(g.stokes), "> 0 (St -> 0 is infinite drag)");
    if (!(g.density_ratio > 0.0))
        throw InputError("gas.density_ratio", shortest(g.density_ratio), "> 0");
    try {
        drag_ = closures::drag_kind(g.drag);
    } catch (const std::exception&) {
        throw InputError("gas.drag", g.drag, "\"wen-yu-stokes\" | \"wen-yu\"");
    }
    stokes_ = g.stokes;
    density_ratio_ = g.density_ratio;
    gravity_ = scene.box.gravity;
    lz_ = box.lz;
    area_ = box.lx * box.ly;
    phi_avg_ = static_cast<double>(particles) * kMass / box.volume();
    if (d.coupling_filter == "hat") {
        filter_ = Filter::Hat;
        if (!(d.coupling_dz > 0.0 && d.coupling_dz <= box.lz))
            throw InputError("dem.coupling_dz", shortest(d.coupling_dz), "(0, L_z]");
        k_ = std::max(1, static_cast<int>(std::lround(box.lz / d.coupling_dz)));
        h_ = box.lz / k_;
        nw_ = 2;
    } else if (d.coupling_filter == "gaussian") {
        filter_ = Filter::Gaussian;
        if (!(d.coupling_width > 0.0 && d.coupling_width <= box.lz))
            throw InputError("dem.coupling_width", shortest(d.coupling_width), "(0, L_z]");
        sigma_ = d.coupling_width;
        k_ = std::max(4, static_cast<int>(std::lround(box.lz / (0.25 * sigma_))));
        h_ = box.lz / k_;
        // Nodes within 4 standard deviations (weight > 3e-4 of the peak).
        const int half = static_cast<int>(std::ceil(4.0 * sigma_ / h_));
        nw_ = 2 * half + 1;
    } else {
        throw InputError("dem.coupling_filter", d.coupling_filter, "\"hat\" | \"gaussian\"");
    }
    k0_.assign(particles, 0);
    w_.assign(particles * static_cast<std::size_t>(nw_), 0.0);
    // Per-slot and per-thread blocks padded to whole cache lines (no false sharing).
    stride_ = (4 * static_cast<std::size_t>(k_) + 7) / 8 * 8;
    buf_.assign(static_cast<std::size_t>(slots) * stride_, 0.0);
    nodes_.assign(static_cast<std::size_t>(threads) * stride_, 0.0);
    u_thread_.assign(static_cast<std::size_t>(threads), U{});
    for (auto* v : {&phi_p_, &ux_p_, &uy_p_, &uz_p_, &c_p_, &q_p_}) v->assign(particles, 0.0);
    partial_.assign(static_cast<std::size_t>(slots) * 8, 0.0);
    if (tab_g_.empty()) build_table();
    // Start the lagged finite-Re drag from the homogeneous value.
    u_sup_ = {0.0, 0.0, gravity_ * closures::uniform_superficial_velocity(phi_avg_, stokes_)};
    u_grid_ = u_sup_[2];
}

namespace {
constexpr int kTableIntervals = 8192;  // on phi in [0, kTableMax]
constexpr double kTableMax = 0.98;

// The seven partial sums of the discrete balance, Sum c (u - v) [3], Sum q u [3], Sum q, as
// named scalars (an array of seven went to the stack: a store-to-load chain per particle),
// added in one fixed order, and stored to a slot's eight doubles (one cache line). The particle
// pass and the held pass between gas passes both use it.
struct BalanceSums {
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0, s5 = 0, s6 = 0;
    void add(double c, double q, double ux, double uy, double uz, double vx, double vy, double vz) {
        s0 += c * (ux - vx);
        s1 += c * (uy - vy);
        s2 += c * (uz - vz);
        s3 += q * ux;
        s4 += q * uy;
        s5 += q * uz;
        s6 += q;
    }
    void store(double* out) const {
        out[0] = s0;
        out[1] = s1;
        out[2] = s2;
        out[3] = s3;
        out[4] = s4;
        out[5] = s5;
        out[6] = s6;
    }
};
}  // namespace

void GasCoupling::build_table() {
    // g(phi) = (1 - phi)^(-2.65) and g' = 2.65 (1 - phi)^(-3.65) at the nodes, for cubic Hermite
    // interpolation: error h^4/384 max|g''''| < 1e-12 relative for phi < 0.8 (it replaces one
    // pow() per particle per step, a fifth of the time of a gas step).
    const double a = closures::kWenYuExponent;
    tab_h_ = kTableMax / kTableIntervals;
    tab_g_.resize(kTableIntervals + 1);
    tab_dg_.resize(kTableIntervals + 1);
    for (int k = 0; k <= kTableIntervals; ++k) {
        const double phi = k * tab_h_;
        tab_g_[k] = std::pow(1.0 - phi, -a);
        tab_dg_[k] = a * std::pow(1.0 - phi, -a - 1.0) * tab_h_;  // scaled by h
    }
}

inline double GasCoupling::wen_yu_factor(double phi) const {
    const double s = phi / tab_h_;
    const int k = static_cast<int>(s);
    if (k >= kTableIntervals || k < 0) return std::pow(1.0 - phi, -closures::kWenYuExponent);
    const double t = s - k, t2 = t * t, t3 = t2 * t;
    const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2,
                 h11 = t3 - t2;
    return h00 * tab_g_[k] + h10 * tab_dg_[k] + h01 * tab_g_[k + 1] + h11 * tab_dg_[k + 1];
}

double GasCoupling::beta_over_phi(double phi, double slip) const {
    if (drag_ == closures::DragKind::WenYuStokes) {
        // 18 (1 - phi)^(-2.65) / St: no 1/phi singularity in the dilute limit.
        return 18.0 * wen_yu_factor(phi) / stokes_;
    }
    return closures::beta_wen_yu(phi, slip, stokes_, density_ratio_) / phi;
}

void GasCoupling::deposit(std::size_t b, std::size_t e, int slot, const double* z, const double* vx,
                          const double* vy, const double* vz) {
    double* buf = buf_.data() + static_cast<std::size_t>(slot) * stride_;
    std::fill(buf, buf + 4 * k_, 0.0);
    if (filter_ == Filter::Hat) {
        // Cloud-in-cell: the hat of width h on the two nodes around z_p. Particles come in
        // spatial order (the engine sorts them by cell), so neighbours mostly share a node
        // pair: sum each run in registers and add it to the grid when the node changes (a +=
        // per particle into the grid is a chain of dependent stores).
        double acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        int cur = -1;
        auto flush = [&]() {
            if (cur < 0) return;
            const int k1 = cur + 1 == k_ ? 0 : cur + 1;
            for (int m = 0; m < 4; ++m) {
                buf[4 * cur + m] += acc[m];
                buf[4 * k1 + m] += acc[4 + m];
            }
        };
        for (std::size_t p = b; p < e; ++p) {
            const double s = z[p] / h_;
            const int k0 = std::min(static_cast<int>(s), k_ - 1);
            const double f = s - k0, w0 = 1.0 - f;
            w_[2 * p] = w0;
            w_[2 * p + 1] = f;
            k0_[p] = k0;
            if (k0 != cur) {
                flush();
                cur = k0;
                for (double& a : acc) a = 0.0;
            }
            acc[0] += w0;
            acc[1] += w0 * vx[p];
            acc[2] += w0 * vy[p];
            acc[3] += w0 * vz[p];
            acc[4] += f;
            acc[5] += f * vx[p];
            acc[6] += f * vy[p];
            acc[7] += f * vz[p];
        }
        flush();
        return;
    }
    const std::size_t nw = static_cast<std::size_t>(nw_);
    for (std::size_t p = b; p < e; ++p) {
        double* w = &w_[p * nw];
        const double s = z[p] / h_;
        int k0;
        if (filter_ == Filter::Hat) {
            // Cloud-in-cell: the hat of width h on the two nodes around z_p.
            k0 = std::min(static_cast<int>(s), k_ - 1);
            const double f = s - k0;
            w[0] = 1.0 - f;
            w[1] = f;
        } else {
            // Periodic Gaussian sampled on the nodes (unwrapped node positions, so images
            // within 4 sigma are all counted), normalised to exactly one particle.
            const int half = nw_ / 2;
            const int kc = static_cast<int>(std::lround(s));
            k0 = kc - half;
            // exp(-d_m^2/(2 s^2)) with d_m = d_0 + m h by the recurrence w_{m+1} = w_m r_m,
            // r_{m+1} = r_m exp(-h^2/s^2): three exponentials per particle instead of nw.
            double sum = 0.0;
            const double inv2s2 = 0.5 / (sigma_ * sigma_);
            const double d0 = k0 * h_ - z[p];
            double wm = std::exp(-d0 * d0 * inv2s2);
            double ratio = std::exp(-(2.0 * d0 * h_ + h_ * h_) * inv2s2);
            const double ratio_step = std::exp(-2.0 * h_ * h_ * inv2s2);
            for (int m = 0; m < nw_; ++m) {
                w[m] = wm;
                sum += wm;
                wm *= ratio;
                ratio *= ratio_step;
            }
            const double inv = 1.0 / sum;
            for (int m = 0; m < nw_; ++m) w[m] *= inv;
            k0 = ((k0 % k_) + k_) % k_;
        }
        k0_[p] = k0;
        int k = k0;
        for (std::size_t m = 0; m < nw; ++m) {
            buf[4 * k] += w[m];
            buf[4 * k + 1] += w[m] * vx[p];
            buf[4 * k + 2] += w[m] * vy[p];
            buf[4 * k + 3] += w[m] * vz[p];
            if (++k == k_) k = 0;
        }
    }
}

void GasCoupling::permute_particles(const std::vector<std::size_t>& order) {
    const auto k0 = k0_;
    const auto w = w_;
    const std::size_t nw = static_cast<std::size_t>(nw_);
    for (std::size_t q = 0; q < order.size(); ++q) {
        k0_[q] = k0[order[q]];
        for (std::size_t m = 0; m < nw; ++m) w_[q * nw + m] = w[order[q] * nw + m];
    }
    // The particle pass's results too: a step between gas passes (dem.coupling_steps > 1)
    // forms the force from them. (In a step with the passes they are overwritten after this.)
    for (auto* v : {&phi_p_, &ux_p_, &uy_p_, &uz_p_, &c_p_, &q_p_}) {
        const ParticleArray copy = *v;
        for (std::size_t q = 0; q < order.size(); ++q) (*v)[q] = copy[order[q]];
    }
}

void GasCoupling::finish_grid(int slots, int tid) {
    // Every thread forms the same node fields in its own copy (identical arithmetic, so the
    // copies are equal): this saves a barrier per step over one thread doing it for all.
    double* phi_k = nodes_.data() + static_cast<std::size_t>(tid) * stride_;
    double* ux_k = phi_k + k_;
    double* uy_k = phi_k + 2 * k_;
    double* uz_k = phi_k + 3 * k_;
    // phi_k = V_p Sum w / (A h): each particle deposits exactly one particle's volume.
    const double vol = kMass / (area_ * h_);
    double num_sum = 0.0, den_sum = 0.0;
    for (int k = 0; k < k_; ++k) {
        double w = 0, wx = 0, wy = 0, wz = 0;
        for (int t = 0; t < slots; ++t) {
            const double* buf = buf_.data() + static_cast<std::size_t>(t) * stride_;
            w += buf[4 * k];
            wx += buf[4 * k + 1];
            wy += buf[4 * k + 2];
            wz += buf[4 * k + 3];
        }
        phi_k[k] = vol * w;
        const double inv = w > 0.0 ? 1.0 / w : 0.0;
        ux_k[k] = wx * inv;
        uy_k[k] = wy * inv;
        uz_k[k] = wz * inv;
        const double phi = phi_k[k];
        if (tid == 0 && phi > 0.0 && phi < 1.0) {
            const double slip = std::fabs(u_sup_[2] - uz_k[k]) / (1.0 - phi);
            const double q = beta_over_phi(phi, slip) * phi / ((1.0 - phi) * (1.0 - phi));
            num_sum += q * uz_k[k];
            den_sum += q;
        }
    }
    if (tid != 0) return;
    // Grid form of eq. [3dperiodic]: (g phi_avg L + Int beta u_z/(1-phi)^2) / Int beta/(1-phi)^2.
    u_grid_ = den_sum > 0.0 ? (gravity_ * phi_avg_ * lz_ + h_ * num_sum) / (h_ * den_sum) : 0.0;
}

bool GasCoupling::particle_pass(std::size_t b, std::size_t e, int slot, int tid, const double* vx,
                                const double* vy, const double* vz) {
    const bool hat = filter_ == Filter::Hat, finite = drag_ == closures::DragKind::WenYu;
    if (hat && !finite) return particle_pass_impl<true, false>(b, e, slot, tid, vx, vy, vz);
    if (hat) return particle_pass_impl<true, true>(b, e, slot, tid, vx, vy, vz);
    if (!finite) return particle_pass_impl<false, false>(b, e, slot, tid, vx, vy, vz);
    return particle_pass_impl<false, true>(b, e, slot, tid, vx, vy, vz);
}

template <bool Hat, bool FiniteRe>
bool GasCoupling::particle_pass_impl(std::size_t b, std::size_t e, int slot, int tid,
                                     const double* vx, const double* vy, const double* vz) {
    // Partial sums in BalanceSums (scalars that stay in registers), and raw restrict pointers,
    // so that the stores below do not make the compiler reload the vectors' data pointers in
    // every iteration. Same operations in the same order as before: the trajectory is
    // bit-identical (dem_bench state_digest, docs/performance.md).
    BalanceSums sums;
    bool ok = true;
    const std::size_t nw = Hat ? 2 : static_cast<std::size_t>(nw_);
    const int nodes = k_;
    const double* __restrict phi_k = nodes_.data() + static_cast<std::size_t>(tid) * stride_;
    const double* __restrict ux_k = phi_k + nodes;
    const double* __restrict uy_k = phi_k + 2 * nodes;
    const double* __restrict uz_k = phi_k + 3 * nodes;
    const double* __restrict wts = w_.data();
    const int* __restrict first = k0_.data();
    double* __restrict phi_out = phi_p_.data();
    double* __restrict ux_out = ux_p_.data();
    double* __restrict uy_out = uy_p_.data();
    double* __restrict uz_out = uz_p_.data();
    double* __restrict c_out = c_p_.data();
    double* __restrict q_out = q_p_.data();
    const double stokes_factor = 18.0 / stokes_;
    for (std::size_t p = b; p < e; ++p) {
        const double* w = wts + p * nw;
        int k = first[p];
        double phi = 0, ux = 0, uy = 0, uz = 0;
        if constexpr (Hat) {
            const int k1 = k + 1 == nodes ? 0 : k + 1;
            phi = w[0] * phi_k[k] + w[1] * phi_k[k1];
            ux = w[0] * ux_k[k] + w[1] * ux_k[k1];
            uy = w[0] * uy_k[k] + w[1] * uy_k[k1];
            uz = w[0] * uz_k[k] + w[1] * uz_k[k1];
        } else {
            for (std::size_t m = 0; m < nw; ++m) {
                phi += w[m] * phi_k[k];
                ux += w[m] * ux_k[k];
                uy += w[m] * uy_k[k];
                uz += w[m] * uz_k[k];
                if (++k == nodes) k = 0;
            }
        }
        if (!(phi < 1.0)) {
            ok = false;
            phi = 0.99;
        }
        double c;
        if constexpr (FiniteRe) {
            // Finite-Re drag needs |u_g - u_s| = |U_s - u_s|/(1 - phi): U_s of the previous step
            // (lagged; the balance below stays exact for the c_p used).
            const double sx = u_sup_[0] - ux, sy = u_sup_[1] - uy, sz = u_sup_[2] - uz;
            const double slip = std::sqrt(sx * sx + sy * sy + sz * sz) / (1.0 - phi);
            c = kMass * beta_over_phi(phi, slip);
        } else {
            // 18 (1 - phi)^(-2.65) / St (beta_over_phi of the Stokes limit, inlined).
            c = kMass * (stokes_factor * wen_yu_factor(phi));
        }
        const double q = c / ((1.0 - phi) * (1.0 - phi));
        phi_out[p] = phi;
        ux_out[p] = ux;
        uy_out[p] = uy;
        uz_out[p] = uz;
        c_out[p] = c;
        q_out[p] = q;
        sums.add(c, q, ux, uy, uz, vx[p], vy[p], vz[p]);
    }
    sums.store(partial_.data() + static_cast<std::size_t>(8 * slot));
    return ok;
}

void GasCoupling::held_pass(std::size_t b, std::size_t e, int slot, const double* vx,
                            const double* vy, const double* vz) {
    BalanceSums sums;
    const double* __restrict ux = ux_p_.data();
    const double* __restrict uy = uy_p_.data();
    const double* __restrict uz = uz_p_.data();
    const double* __restrict cp = c_p_.data();
    const double* __restrict qp = q_p_.data();
    for (std::size_t p = b; p < e; ++p)
        sums.add(cp[p], qp[p], ux[p], uy[p], uz[p], vx[p], vy[p], vz[p]);
    sums.store(partial_.data() + static_cast<std::size_t>(8 * slot));
}

void GasCoupling::solve_superficial_velocity(int slots, int tid, double n_weight) {
    // Every thread sums the partials in the same order (equal results in every copy).
    double s[7] = {0, 0, 0, 0, 0, 0, 0};
    for (int t = 0; t < slots; ++t)
        for (int m = 0; m < 7; ++m) s[m] += partial_[static_cast<std::size_t>(8 * t + m)];
    // Total gas force Sum c[(u - v) - (u - U)/(1-phi)^2] = target: (0, 0, N m g).
    std::array<double, 3>& u = u_thread_[static_cast<std::size_t>(tid)].u;
    u[0] = (-s[0] + s[3]) / s[6];
    u[1] = (-s[1] + s[4]) / s[6];
    u[2] = (n_weight - s[2] + s[5]) / s[6];
    if (tid == 0) u_sup_ = u;  // read by others only after the next barrier
}

void GasCoupling::add_forces(std::size_t b, std::size_t e, int tid, const double* vx,
                             const double* vy, const double* vz, double* fx, double* fy,
                             double* fz) const {
    const std::array<double, 3>& u = u_thread_[static_cast<std::size_t>(tid)].u;
    for (std::size_t p = b; p < e; ++p) {
        const double c = c_p_[p], q = q_p_[p];
        fx[p] += c * (ux_p_[p] - vx[p]) - q * (ux_p_[p] - u[0]);
        fy[p] += c * (uy_p_[p] - vy[p]) - q * (uy_p_[p] - u[1]);
        fz[p] += c * (uz_p_[p] - vz[p]) - q * (uz_p_[p] - u[2]);
    }
}

}  // namespace bedwave::dem
