#include "dem/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "core/errors.hpp"
#include "dem/initial_state.hpp"

namespace bedwave::dem {

namespace {

std::string num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::pair<std::size_t, std::size_t> block(std::size_t n, int nt, int tid) {
    const auto t = static_cast<std::size_t>(tid), T = static_cast<std::size_t>(nt);
    return {n * t / T, n * (t + 1) / T};
}

// The compile-time physics of a scene (HOOMD-style: the pair loop is instantiated for it).
template <bool F, bool C, bool G, bool S>
struct Physics {
    static constexpr bool friction = F;  // tangential spring with history, torques
    static constexpr bool cohesion = C;  // van der Waals attraction to s_cut
    static constexpr bool gas = G;       // 1D gas coupling
    static constexpr bool shear = S;     // Lees-Edwards
};

// Runs body(tid) on nt threads. One thread runs it directly: an OpenMP region, even of one
// thread, costs microseconds per step in libgomp (futex wake-ups), which dominates small
// systems. The barriers and singles inside body are then orphaned constructs (no-ops).
template <class Body>
void run_parallel(int nt, Body& body) {
    if (nt == 1) {
        body(0);
        return;
    }
#pragma omp parallel num_threads(nt)
    body(omp_get_thread_num());
}

}  // namespace

// How to add a physics flag: add a bool to Physics, a bit to the index below and branch on
// it with `if constexpr` in step_impl/forces_impl; the table covers every combination.
struct StepTable {
    template <int Index>
    static void bind_index(Engine& e) {
        Engine::bind<
            Physics<(Index & 8) != 0, (Index & 4) != 0, (Index & 2) != 0, (Index & 1) != 0>>(e);
    }
    template <int... I>
    static void bind(Engine& e, int index, std::integer_sequence<int, I...>) {
        ((index == I ? bind_index<I>(e) : void()), ...);
    }
    static void select(Engine& e, bool friction, bool cohesion, bool gas, bool shear) {
        const int index = (friction ? 8 : 0) | (cohesion ? 4 : 0) | (gas ? 2 : 0) | (shear ? 1 : 0);
        bind(e, index, std::make_integer_sequence<int, 16>{});
    }
};

template <class P>
void Engine::bind(Engine& e) {
    e.step_plain_ = &Engine::step_impl<P, false>;
    e.step_collect_ = &Engine::step_impl<P, true>;
    e.init_forces_ = &Engine::initial_forces_impl<P>;
}

std::size_t particle_count(const Scene& scene) {
    const auto& b = scene.box;
    const double v = b.size[0] * b.size[1] * b.size[2];
    return static_cast<std::size_t>(std::llround(b.phi_avg * v / kMass));
}

double time_step(const Scene& scene, const ContactParams& cp) {
    const double f = scene.dem.dt_factor;
    if (!(f > 0.0 && f <= 0.2)) {
        throw InputError("dem.dt_factor", num(f),
                         "(0, 0.2]: dt = dt_factor t_c must resolve the contact");
    }
    return f * cp.t_collision;
}

Engine::Engine(const Scene& scene, int realization) {
    setup(scene, particle_count(scene));
    std::seed_seq seq{static_cast<std::uint64_t>(scene.dem.seed),
                      static_cast<std::uint64_t>(realization), std::uint64_t{0x6265647761766500}};
    std::mt19937_64 rng(seq);
    s_ = make_initial_state(scene, box_, particle_count(scene), rng);
    initial_forces();
}

Engine::Engine(const Scene& scene, const ParticleState& initial) {
    setup(scene, initial.size());
    s_ = initial;
    for (std::size_t i = 0; i < s_.size(); ++i) {
        double vx = 0.0;
        box_.wrap(s_.x[i], s_.y[i], s_.z[i], vx);
    }
    initial_forces();
}

void Engine::setup(const Scene& scene, std::size_t n) {
    cp_ = ContactParams::derive(scene.particles);
    dt_ = time_step(scene, cp_);
    const auto& b = scene.box;
    for (int d = 0; d < 3; ++d) {
        // The parser only bounds the edges by 2; the real bound needs the interaction range,
        // which grows with the cohesion cut-off (Bo > 0).
        const double bound = 2.0 * cp_.cutoff() + 0.02;
        if (!(b.size[d] > bound)) {
            throw InputError("box.size", num(b.size[d]),
                             "every edge > " + num(bound) +
                                 " (twice the interaction range " + num(cp_.cutoff()) +
                                 " plus 0.02, for the minimum image)");
        }
    }
    if (!(b.gravity >= 0.0)) throw InputError("box.gravity", num(b.gravity), ">= 0");
    if (!std::isfinite(b.shear_rate))
        throw InputError("box.shear_rate", num(b.shear_rate), "finite");
    if (scene.dem.threads < 0) throw InputError("dem.threads", num(scene.dem.threads), ">= 0");
    if (!(scene.dem.initial_temperature >= 0.0))
        throw InputError("dem.initial_temperature", num(scene.dem.initial_temperature), ">= 0");
    box_ = PeriodicBox{b.size[0], b.size[1], b.size[2], b.shear_rate, 0.0};
    gravity_ = b.gravity;
    gas_on_ = scene.gas.enabled;
    threads_ = scene.dem.threads > 0 ? scene.dem.threads : omp_get_max_threads();
    threads_ = std::max(1, threads_);
    // dem.threads = 0 (auto): below kAutoParticlesPerThread particles per thread the per-step
    // fork/join and reduction cost more than the pair work saves (measured: 504 particles ran
    // 3x slower on 2 threads than on 1), so small boxes run on one thread.
    constexpr std::size_t kAutoParticlesPerThread = 2000;
    if (scene.dem.threads == 0) {
        const auto fit = std::max<std::size_t>(1, n / kAutoParticlesPerThread);
        threads_ = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads_), fit));
    }
    // One particle may move 0.1 d_p per step at most: beyond that contacts are missed.
    v_bound2_ = (0.1 / dt_) * (0.1 / dt_);
    StepTable::select(*this, cp_.friction(), cp_.cohesion(), gas_on_, box_.shear_rate != 0.0);
    threads_ = static_cast<int>(
        std::min<std::size_t>(static_cast<std::size_t>(threads_), std::max<std::size_t>(n, 1)));
    if (gas_on_) gas_.configure(scene, box_, n, threads_);
}

void Engine::initial_forces() {
    const std::size_t n = s_.size();
    for (auto* v : {&fx_, &fy_, &fz_, &tx_, &ty_, &tz_}) v->assign(n, 0.0);
    pvx_.assign(n, 0.0);
    tbuf_.assign(threads_, std::vector<Packed8>(n));
    pos_.assign(n, Packed4{});
    vel_.assign(n, Packed8{});
    slots_.assign(threads_, ThreadSlot{});
    if (s_.id.size() != n) {
        s_.id.resize(n);
        for (std::size_t p = 0; p < n; ++p) s_.id[p] = static_cast<std::uint32_t>(p);
    }
    nl_.configure(box_, cp_.cutoff(), skin_, cp_.friction());
    sort_particles();
    rebuild_list();
    (this->*init_forces_)(false);
}

// Renumbers the particles in cell order (z-major) when the list is rebuilt. Contiguous index
// blocks are then slabs in z: each thread's particles interact mostly with its own (few pairs
// cross a block, so little data moves between cores), and partners are close in memory.
// Small systems (all arrays in L1) keep their numbering. Deterministic: a function of the
// positions at the (deterministic) rebuild steps, so restarts stay bit-exact.
void Engine::sort_particles() {
    constexpr std::size_t kSortMinParticles = 512;
    const std::size_t n = s_.size();
    if (n < kSortMinParticles) return;
    std::vector<int> key(n);
    int max_key = 0;
    for (std::size_t p = 0; p < n; ++p) {
        key[p] = nl_.cell_index(s_.x[p], s_.y[p], s_.z[p]);
        max_key = std::max(max_key, key[p]);
    }
    // Stable counting sort: order[new] = old.
    std::vector<std::size_t> count(static_cast<std::size_t>(max_key) + 2, 0), order(n);
    for (int k : key) ++count[static_cast<std::size_t>(k) + 1];
    for (std::size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
    bool identity = true;
    for (std::size_t p = 0; p < n; ++p) {
        const std::size_t q = count[static_cast<std::size_t>(key[p])]++;
        order[q] = p;
        identity = identity && q == p;
    }
    sorted_history_.clear();
    if (identity) {
        sorted_history_ = nl_.history_entries();
        return;
    }
    std::vector<std::uint32_t> inv(n);
    for (std::size_t q = 0; q < n; ++q) inv[order[q]] = static_cast<std::uint32_t>(q);
    for (auto h : nl_.history_entries()) {
        const std::uint32_t a = inv[h.a], b = inv[h.b];
        h.a = std::min(a, b);
        h.b = std::max(a, b);
        sorted_history_.push_back(h);
    }
    auto permute = [&](auto& v) {
        auto copy = v;
        for (std::size_t q = 0; q < n; ++q) v[q] = copy[order[q]];
    };
    for (auto* v : {&s_.x, &s_.y, &s_.z, &s_.vx, &s_.vy, &s_.vz, &s_.wx, &s_.wy, &s_.wz, &fx_, &fy_,
                    &fz_, &tx_, &ty_, &tz_})
        permute(*v);
    if (s_.id.size() == n) permute(s_.id);
    for (std::size_t p = 0; p < n; ++p) pack(p);
    nl_.forget();  // the old entries use the old numbering; history comes from sorted_history_
}

void Engine::rebuild_list() {
    nl_.build(s_, box_);
    moved_ = 0.0;
    offset_moved_ = 0.0;
}

void Engine::step(long long n, bool collect, bool pairs) {
    for (long long k = 0; k < n; ++k) {
        if (collect && k == n - 1) {
            (this->*step_collect_)(pairs);
        } else {
            (this->*step_plain_)(false);
        }
    }
}

template <class P>
void Engine::initial_forces_impl(bool) {
    const std::size_t n = s_.size();
    auto body = [&](int tid) {
        const auto [b, e] = block(n, threads_, tid);
        for (std::size_t p = b; p < e; ++p) pack(p);
#pragma omp barrier
        forces_impl<P, false>(tid, b, e, false);
    };
    run_parallel(threads_, body);
}

template <class P, bool Collect>
void Engine::step_impl(bool pairs) {
    const std::size_t n = s_.size();
    const int nt = threads_;
    const double dt = dt_, hdm = 0.5 * dt / kMass, hdi = 0.5 * dt / kInertia;
    if constexpr (P::shear) {
        // The upper image moves by shear_rate L_y dt in x.
        const double d = box_.jump() * dt;
        box_.offset += d;
        box_.offset -= box_.lx * std::floor(box_.offset / box_.lx);
        offset_moved_ += std::fabs(d);
    }
    ++step_;
    bool rebuilt = false;
    ParticleState& s = s_;
    auto body = [&](int tid) {
        const auto [b, e] = block(n, nt, tid);
        ThreadSlot& sl = slots_[static_cast<std::size_t>(tid)];
        // Locals (not members) in the loops, so stores to the particle arrays cannot alias them.
        const PeriodicBox box = box_;
        const double v_bound2 = v_bound2_;
        double max_v2 = 0.0;
        long long bad = -1;
        // First half-kick and drift (raw local pointers: the loop is memory-bound and must not
        // reload the vectors' data pointers).
        double* __restrict px = s.x.data();
        double* __restrict py = s.y.data();
        double* __restrict pz = s.z.data();
        double* __restrict vx = s.vx.data();
        double* __restrict vy = s.vy.data();
        double* __restrict vz = s.vz.data();
        double* __restrict wx = s.wx.data();
        double* __restrict wy = s.wy.data();
        double* __restrict wz = s.wz.data();
        const double* __restrict fx = fx_.data();
        const double* __restrict fy = fy_.data();
        const double* __restrict fz = fz_.data();
        const double* __restrict tx = tx_.data();
        const double* __restrict ty = ty_.data();
        const double* __restrict tz = tz_.data();
        Packed4* __restrict pos = pos_.data();
        Packed8* __restrict vel = vel_.data();
        for (std::size_t p = b; p < e; ++p) {
            vx[p] += fx[p] * hdm;
            vy[p] += fy[p] * hdm;
            vz[p] += fz[p] * hdm;
            if constexpr (P::friction) {
                wx[p] += tx[p] * hdi;
                wy[p] += ty[p] * hdi;
                wz[p] += tz[p] * hdi;
            }
            double x = px[p] + vx[p] * dt, y = py[p] + vy[p] * dt, z = pz[p] + vz[p] * dt;
            const double v2 = vx[p] * vx[p] + vy[p] * vy[p] + vz[p] * vz[p];
            max_v2 = std::max(max_v2, v2);
            if (!(v2 <= v_bound2) && bad < 0) bad = static_cast<long long>(p);
            double vxp = vx[p];
            box.wrap(x, y, z, vxp);
            px[p] = x;
            py[p] = y;
            pz[p] = z;
            vx[p] = vxp;
            pos[p] = Packed4{{x, y, z, 0.0}};
            vel[p] = Packed8{{vxp, vy[p], vz[p], wx[p], wy[p], wz[p], 0.0, 0.0}};
        }
        sl.max_v2 = max_v2;
        sl.bad_particle = bad;
#pragma omp barrier
        // Every thread takes the same decision from the same slots (no extra barrier unless a
        // rebuild is due). The displacement bound since the last build is the sum over steps of
        // the largest speed times dt: no per-particle displacement arrays, and it overestimates
        // the largest displacement only a little because the fastest particles stay fast.
        double v2 = 0.0;
        bool stop = false;
        for (const auto& t : slots_) {
            v2 = std::max(v2, t.max_v2);
            stop = stop || t.bad_particle >= 0;
        }
        if (!stop && nl_.needs_rebuild(moved_ + std::sqrt(v2) * dt, offset_moved_)) {
#pragma omp single
            sort_particles();
            nl_.build_threaded(s_, box_, tid, nt);  // all threads take part
#pragma omp single
            {
                nl_.set_history(sorted_history_);
                rebuilt = true;
            }
        }
        if (!stop) {
            forces_impl<P, Collect>(tid, b, e, pairs);
            // Second half-kick with F(t + dt).
            for (std::size_t p = b; p < e; ++p) {
                s.vx[p] += fx_[p] * hdm;
                s.vy[p] += fy_[p] * hdm;
                s.vz[p] += fz_[p] * hdm;
                if constexpr (P::friction) {
                    s.wx[p] += tx_[p] * hdi;
                    s.wy[p] += ty_[p] * hdi;
                    s.wz[p] += tz_[p] * hdi;
                }
            }
        }
    };
    run_parallel(nt, body);
    // Displacement bookkeeping of the list, outside the region (threads only read it inside).
    double v2 = 0.0;
    bool bad = false;
    for (const auto& t : slots_) {
        v2 = std::max(v2, t.max_v2);
        bad = bad || t.bad_particle >= 0;
    }
    if (rebuilt) {
        moved_ = 0.0;
        offset_moved_ = 0.0;
    } else {
        moved_ += std::sqrt(v2) * dt;
    }
    for (const auto& t : slots_) bad = bad || t.worst_overlap > 0.5 || t.gas_bad;
    if (bad) report_blow_up(step_);
    if constexpr (Collect) {
        virial_.fill(0.0);
        potential_ = 0.0;
        pairs_out_.clear();
        for (auto& t : slots_) {
            for (int k = 0; k < 9; ++k) virial_[k] += t.virial[k];
            potential_ += t.potential;
            pairs_out_.insert(pairs_out_.end(), t.pairs.begin(), t.pairs.end());
        }
    }
}

template <class P, bool Collect>
void Engine::forces_impl(int tid, std::size_t b, std::size_t e, bool pairs) {
    const std::size_t n = s_.size();
    const int nt = threads_;
    ParticleState& s = s_;
    ThreadSlot& sl = slots_[static_cast<std::size_t>(tid)];
    sl.worst_overlap = 0.0;
    sl.gas_bad = false;
    if constexpr (Collect) {
        sl.virial.fill(0.0);
        sl.potential = 0.0;
        sl.pairs.clear();
    }
    // This thread's packed force/torque buffer (summed over threads in a fixed order below).
    Packed8* __restrict fb = tbuf_[static_cast<std::size_t>(tid)].data();
    std::fill(fb, fb + n, Packed8{});
    const double* gvx = s.vx.data();
    if constexpr (P::gas) {
        if constexpr (P::shear) {
            // The gas shares the Lees-Edwards mean flow: drag acts on the peculiar velocity.
            for (std::size_t p = b; p < e; ++p) pvx_[p] = s.vx[p] - box_.mean_flow_x(s.y[p]);
            gvx = pvx_.data();
        }
        gas_.deposit(b, e, tid, s.z.data(), gvx, s.vy.data(), s.vz.data());
#pragma omp barrier
        gas_.finish_grid(nt, tid);
        if (!gas_.particle_pass(b, e, tid, gvx, s.vy.data(), s.vz.data())) sl.gas_bad = true;
    }

    // Pair loop over this thread's rows (PotentialPair<ContactEvaluator<...>>).
    const ContactEvaluator<P::friction, P::cohesion> eval{cp_, dt_};
    const PeriodicBox box = box_;
    const double cut = cp_.cutoff(), cut2 = cut * cut;
    double worst_overlap = 0.0;
    std::uint32_t worst_i = 0, worst_j = 0;
    const std::uint32_t* start = nl_.row_start();
    const std::uint32_t* partner = nl_.partner();
    double* hist = P::friction ? nl_.xi() : nullptr;
    // Packed copies (x, y, z) and (v, w) written by the drift: one cache line per partner.
    const Packed4* __restrict pos = pos_.data();
    const Packed8* __restrict vel = vel_.data();
    for (std::size_t i = b; i < e; ++i) {
        double fxi = 0, fyi = 0, fzi = 0, txi = 0, tyi = 0, tzi = 0;
        const double xi0 = pos[i].v[0], yi0 = pos[i].v[1], zi0 = pos[i].v[2];
        for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
            const std::uint32_t j = partner[k];
            double dx = xi0 - pos[j].v[0], dy = yi0 - pos[j].v[1], dz = zi0 - pos[j].v[2];
            const double jump = box.minimum_image<P::shear>(dx, dy, dz);
            const double r2 = dx * dx + dy * dy + dz * dz;
            if (r2 >= cut2) {
                if constexpr (P::friction) {
                    // Out of range: a contact that opened this step loses its history.
                    double* h = hist + 3 * k;
                    if (h[0] != 0.0 || h[1] != 0.0 || h[2] != 0.0) h[0] = h[1] = h[2] = 0.0;
                }
                continue;
            }
            const double* vi = vel[i].v;
            const double* vj = vel[j].v;
            double wsx = 0, wsy = 0, wsz = 0;
            if constexpr (P::friction) {
                wsx = vi[3] + vj[3];
                wsy = vi[4] + vj[4];
                wsz = vi[5] + vj[5];
            }
            const PairResult r =
                eval(dx, dy, dz, r2, vi[0] - vj[0] + jump, vi[1] - vj[1], vi[2] - vj[2], wsx, wsy,
                     wsz, P::friction ? hist + 3 * k : nullptr);
            fxi += r.fx;
            fyi += r.fy;
            fzi += r.fz;
            double* fj = fb[j].v;
            fj[0] -= r.fx;
            fj[1] -= r.fy;
            fj[2] -= r.fz;
            if constexpr (P::friction) {
                // Equal spheres: the same torque on both partners.
                txi += r.tx;
                tyi += r.ty;
                tzi += r.tz;
                fj[3] += r.tx;
                fj[4] += r.ty;
                fj[5] += r.tz;
            }
            if (r.overlap > worst_overlap) {
                worst_overlap = r.overlap;
                worst_i = static_cast<std::uint32_t>(i);
                worst_j = j;
            }
            if constexpr (Collect) {
                const double l[3] = {dx, dy, dz}, f[3] = {r.fx, r.fy, r.fz};
                for (int a = 0; a < 3; ++a)
                    for (int c = 0; c < 3; ++c) sl.virial[3 * a + c] += l[a] * f[c];
                if (r.overlap > 0.0) {
                    sl.potential += 0.5 * cp_.k_n * r.overlap * r.overlap;
                    if constexpr (P::friction) {
                        const double* h = hist + 3 * k;
                        sl.potential += 0.5 * cp_.k_t * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
                    }
                }
                if (pairs) {
                    const auto iu = static_cast<std::uint32_t>(i);
                    const double sg = iu < j ? 1.0 : -1.0;  // PairForce has i < j
                    sl.pairs.push_back(PairForce{std::min(iu, j),
                                                 std::max(iu, j),
                                                 {sg * dx, sg * dy, sg * dz},
                                                 {sg * r.fx, sg * r.fy, sg * r.fz},
                                                 r.overlap > 0.0});
                }
            }
        }
        double* fi = fb[i].v;
        fi[0] += fxi;
        fi[1] += fyi;
        fi[2] += fzi;
        if constexpr (P::friction) {
            fi[3] += txi;
            fi[4] += tyi;
            fi[5] += tzi;
        }
    }
    sl.worst_overlap = worst_overlap;
    sl.worst_i = worst_i;
    sl.worst_j = worst_j;
#pragma omp barrier
    if constexpr (P::gas) {
        gas_.solve_superficial_velocity(nt, tid, static_cast<double>(n) * kMass * gravity_);
    }
    // Fixed-order reduction of the thread buffers: deterministic for a thread count.
    for (std::size_t p = b; p < e; ++p) {
        double f[6] = {0, 0, 0, 0, 0, 0};
        for (int th = 0; th < nt; ++th) {
            const double* src = tbuf_[static_cast<std::size_t>(th)][p].v;
            for (int c = 0; c < 6; ++c) f[c] += src[c];
        }
        fx_[p] = f[0];
        fy_[p] = f[1];
        fz_[p] = f[2];
        tx_[p] = f[3];
        ty_[p] = f[4];
        tz_[p] = f[5];
    }
    const double weight = kMass * gravity_;
    for (std::size_t p = b; p < e; ++p) fz_[p] -= weight;
    if constexpr (P::gas) {
        gas_.add_forces(b, e, tid, gvx, s.vy.data(), s.vz.data(), fx_.data(), fy_.data(),
                        fz_.data());
    }
}

void Engine::report_blow_up(long long step) const {
    const std::string where = "DEM blow-up at step " + std::to_string(step) +
                              " (t = " + num(time()) + ", dt = " + num(dt_) + "): ";
    for (const auto& t : slots_) {
        if (t.bad_particle >= 0) {
            const auto p = static_cast<std::size_t>(t.bad_particle);
            const double v =
                std::sqrt(s_.vx[p] * s_.vx[p] + s_.vy[p] * s_.vy[p] + s_.vz[p] * s_.vz[p]);
            if (!std::isfinite(v)) {
                throw RunError(where + "particle " + std::to_string(p) +
                               " has a non-finite velocity; likely cause: an unstable time step "
                               "(reduce dem.dt_factor) or an invalid initial state");
            }
            throw RunError(where + "particle " + std::to_string(p) + " moves at |v| = " + num(v) +
                           ", more than 0.1 d_p per step (bound " + num(0.1 / dt_) +
                           "); likely cause: dem.dt_factor too large for these velocities, or "
                           "energy injected by an unstable force (gas drag with too small "
                           "gas.stokes for this dt)");
        }
    }
    for (const auto& t : slots_) {
        if (t.worst_overlap > 0.5) {
            throw RunError(where + "particles " + std::to_string(t.worst_i) + " and " +
                           std::to_string(t.worst_j) + " overlap by " + num(t.worst_overlap) +
                           " d_p (> 0.5); likely cause: particles.stiffness too low for the "
                           "impact speeds, or dem.dt_factor too large");
        }
    }
    for (const auto& t : slots_) {
        if (t.gas_bad) {
            throw RunError(where +
                           "the coarse-grained volume fraction reached 1 at a particle; "
                           "likely cause: a collapsed packing (check particles.stiffness) or a "
                           "coupling grid finer than a particle (dem.coupling_dz, "
                           "dem.coupling_width)");
        }
    }
    throw RunError(where + "unknown cause");
}

BoxStats Engine::stats() const {
    BoxStats st;
    const std::size_t n = s_.size();
    if (n == 0) return st;
    double mean[3] = {0, 0, 0}, ke = 0, kr = 0;
    for (std::size_t p = 0; p < n; ++p) {
        mean[0] += s_.vx[p] - box_.mean_flow_x(s_.y[p]);
        mean[1] += s_.vy[p];
        mean[2] += s_.vz[p];
        ke += s_.vx[p] * s_.vx[p] + s_.vy[p] * s_.vy[p] + s_.vz[p] * s_.vz[p];
        kr += s_.wx[p] * s_.wx[p] + s_.wy[p] * s_.wy[p] + s_.wz[p] * s_.wz[p];
        st.momentum[0] += kMass * s_.vx[p];
        st.momentum[1] += kMass * s_.vy[p];
        st.momentum[2] += kMass * s_.vz[p];
    }
    const double inv_n = 1.0 / static_cast<double>(n);
    for (double& m : mean) m *= inv_n;
    std::array<double, 9> kin{};
    for (std::size_t p = 0; p < n; ++p) {
        const double c[3] = {s_.vx[p] - box_.mean_flow_x(s_.y[p]) - mean[0], s_.vy[p] - mean[1],
                             s_.vz[p] - mean[2]};
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) kin[3 * a + b] += c[a] * c[b];
    }
    st.kinetic_translational = 0.5 * kMass * ke;
    st.kinetic_energy = st.kinetic_translational + 0.5 * kInertia * kr;
    st.temperature = (kin[0] + kin[4] + kin[8]) * inv_n / 3.0;
    const double inv_v = 1.0 / box_.volume();
    for (int k = 0; k < 9; ++k) st.stress[k] = (kMass * kin[k] + virial_[k]) * inv_v;
    st.pressure = (st.stress[0] + st.stress[4] + st.stress[8]) / 3.0;
    st.potential_energy = potential_;
    return st;
}

Engine::Snapshot Engine::save() const {
    Snapshot snap;
    snap.particles = s_;
    snap.fx = fx_;
    snap.fy = fy_;
    snap.fz = fz_;
    snap.tx = tx_;
    snap.ty = ty_;
    snap.tz = tz_;
    snap.history = nl_.history_entries();
    snap.offset = box_.offset;
    snap.u_sup = superficial_velocity_vector();
    snap.step = step_;
    snap.moved = moved_;
    snap.offset_moved = offset_moved_;
    return snap;
}

void Engine::restore(const Snapshot& snap) {
    if (snap.particles.size() != s_.size()) {
        throw RunError("checkpoint holds " + std::to_string(snap.particles.size()) +
                       " particles, the scene " + std::to_string(s_.size()));
    }
    s_ = snap.particles;
    fx_ = snap.fx;
    fy_ = snap.fy;
    fz_ = snap.fz;
    tx_ = snap.tx;
    ty_ = snap.ty;
    tz_ = snap.tz;
    box_.offset = snap.offset;
    if (gas_on_) gas_.set_superficial_velocity(snap.u_sup);
    step_ = snap.step;
    if (s_.id.size() != s_.size()) {
        s_.id.resize(s_.size());
        for (std::size_t p = 0; p < s_.size(); ++p) s_.id[p] = static_cast<std::uint32_t>(p);
    }
    // A list for the restored positions (no renumbering here: the next rebuild, and its sort,
    // happen at the same step as in the uninterrupted run because the bookkeeping is restored).
    rebuild_list();
    nl_.set_history(snap.history);
    moved_ = snap.moved;
    offset_moved_ = snap.offset_moved;
}

}  // namespace bedwave::dem
