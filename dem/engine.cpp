#include "dem/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/errors.hpp"
#include "core/format.hpp"
#include "dem/contact/models.hpp"
#include "dem/initial_state.hpp"

namespace bedwave::dem {

namespace {

// Particles per chunk of the partial sums (gas grid, U_s balance): small enough for a
// balanced split of a 1500-particle box over 2 threads, and at most kMaxChunks chunks so the
// per-chunk grid buffers stay small in large boxes. (Chunks may be empty in tiny systems.)
constexpr std::size_t kChunkParticles = 64;
constexpr std::size_t kMaxChunks = 128;

// The compile-time physics of a scene (HOOMD-style: the pair loop is instantiated for it): the
// contact evaluator of its slot models and the two flags of the step itself.
template <class Eval, bool G, bool S>
struct Physics {
    using Evaluator = Eval;
    static constexpr bool history = Eval::kHistory;  // per-pair tangential history
    static constexpr bool torque = Eval::kTorque;    // torques, rotation integrated
    static constexpr bool gas = G;                   // 1D gas coupling
    static constexpr bool shear = S;                 // Lees-Edwards
};

// Calls f.template operator()<B>() with B = b.
template <class F>
void with_flag(bool b, F&& f) {
    if (b) {
        f.template operator()<true>();
    } else {
        f.template operator()<false>();
    }
}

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

// Every combination of the slot lists (dem/contact/models.hpp) and the gas and shear flags is
// instantiated; a new contact sub-model is one more entry in its list there. How to add a
// physics flag of the step: a bool in Physics, one more with_flag below, and `if constexpr` on
// it in one_step/compute_forces.
struct StepTable {
    static void select(Engine& e, const ContactModels& models, bool gas, bool shear) {
        with_evaluator(models, [&]<class Eval>() {
            with_flag(gas, [&]<bool G>() {
                with_flag(shear, [&]<bool S>() { Engine::bind<Physics<Eval, G, S>>(e); });
            });
        });
    }
};

template <class P>
void Engine::bind(Engine& e) {
    e.run_ = &Engine::run_steps<P>;
    e.init_forces_ = &Engine::initial_forces_impl<P>;
    e.models_ = P::Evaluator::models();
    e.history_ = P::history;
}

std::size_t particle_count(const Scene& scene) {
    return static_cast<std::size_t>(contact::particle_count(scene.box.size, scene.box.phi_avg));
}

double time_step(const Scene& scene, const ContactParams& cp) {
    const double f = scene.dem.dt_factor;
    if (!(f > 0.0 && f <= 0.2)) {
        throw InputError("dem.dt_factor", shortest(f),
                         "(0, 0.2]: dt = dt_factor t_c must resolve the contact");
    }
    return contact::time_step(f, cp.t_collision);
}

Engine::Engine(const Scene& scene, int realization) {
    setup(scene, particle_count(scene));
    std::seed_seq seq{static_cast<std::uint64_t>(scene.dem.seed),
                      static_cast<std::uint64_t>(realization), std::uint64_t{0x6265647761766500}};
    std::mt19937_64 rng(seq);
    s_ = make_initial_state(scene, st_.box, particle_count(scene), rng);
    initial_forces();
}

Engine::Engine(const Scene& scene, const ParticleState& initial) {
    setup(scene, initial.size());
    s_ = initial;
    for (std::size_t i = 0; i < s_.size(); ++i) {
        double vx = 0.0;
        st_.box.wrap(s_.x[i], s_.y[i], s_.z[i], vx);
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
            throw InputError("box.size", shortest(b.size[d]),
                             "every edge > " + shortest(bound) + " (twice the interaction range " +
                                 shortest(cp_.cutoff()) + " plus 0.02, for the minimum image)");
        }
    }
    if (!(b.gravity >= 0.0)) throw InputError("box.gravity", shortest(b.gravity), ">= 0");
    if (!std::isfinite(b.shear_rate))
        throw InputError("box.shear_rate", shortest(b.shear_rate), "finite");
    if (scene.dem.threads < 0) throw InputError("dem.threads", shortest(scene.dem.threads), ">= 0");
    if (!(scene.dem.initial_temperature >= 0.0))
        throw InputError("dem.initial_temperature", shortest(scene.dem.initial_temperature),
                         ">= 0");
    st_.box = PeriodicBox{b.size[0], b.size[1], b.size[2], b.shear_rate, 0.0};
    gravity_ = b.gravity;
    gas_on_ = scene.gas.enabled;
    gas_every_ = std::max(1, scene.dem.coupling_steps);
    threads_ = scene.dem.threads > 0 ? scene.dem.threads : omp_get_max_threads();
    threads_ = std::max(1, threads_);
    // dem.threads = 0 (auto): at least kAutoParticlesPerThread particles per thread. Measured
    // on the 2-core VM (travelling-wave scene, docs/performance.md): 2 threads give 1.0x at
    // N = 1513, 1.15x at 2965, 1.3-1.5x from 6000 to 24000 and 2.4x at 96807.
    constexpr std::size_t kAutoParticlesPerThread = 1000;
    if (scene.dem.threads == 0) {
        const auto fit = std::max<std::size_t>(1, n / kAutoParticlesPerThread);
        threads_ = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads_), fit));
    }
    // One particle may move 0.1 d_p per step at most: beyond that contacts are missed.
    v_bound2_ = (0.1 / dt_) * (0.1 / dt_);
    StepTable::select(*this, choose_contact_models(cp_), gas_on_, st_.box.shear_rate != 0.0);
    // Chunks: a function of N only (the partial sums then do not depend on the thread count);
    // thread blocks are whole chunks.
    const std::size_t nchunk =
        std::clamp<std::size_t>((n + kChunkParticles - 1) / kChunkParticles, 1, kMaxChunks);
    chunk_.resize(nchunk + 1);
    for (std::size_t c = 0; c <= nchunk; ++c)
        chunk_[c] = std::min(n, (n * c / nchunk + 15) / 16 * 16);
    chunk_[nchunk] = n;
    threads_ = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads_), nchunk));
    // Packed copies only where they are needed: with gas, every read of another thread's
    // particles (contact list, pair loop) happens before the U_s barrier and every write (kick,
    // drift) after it; without gas nothing separates this step's pair loop from the next
    // step's drift on another thread but the parity copies (cheaper than a second barrier).
    packed_ = threads_ > 1 && !gas_on_;
    block_chunk_.resize(static_cast<std::size_t>(threads_) + 1);
    for (int t = 0; t <= threads_; ++t)
        block_chunk_[static_cast<std::size_t>(t)] = static_cast<int>(
            nchunk * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads_));
    block_.resize(static_cast<std::size_t>(threads_) + 1);
    for (int t = 0; t <= threads_; ++t)
        block_[static_cast<std::size_t>(t)] = chunk_[static_cast<std::size_t>(first_chunk(t))];
    if (gas_on_) gas_.configure(scene, st_.box, n, threads_, static_cast<int>(nchunk));
}

int Engine::first_chunk(int tid) const {
    return block_chunk_[static_cast<std::size_t>(tid)];
}

void Engine::pack(int parity, std::size_t p) {
    if (!packed_) return;
    pos_[parity][p] = Packed4{{s_.x[p], s_.y[p], s_.z[p], 0.0}};
    vel_[parity][p] =
        Packed8{{s_.vx[p], s_.vy[p], s_.vz[p], s_.wx[p], s_.wy[p], s_.wz[p], 0.0, 0.0}};
}

void Engine::initial_forces() {
    const std::size_t n = s_.size();
    for (auto* v : {&fx_, &fy_, &fz_, &tx_, &ty_, &tz_}) v->assign(n, 0.0);
    pvx_.assign(n, 0.0);
    for (int par = 0; par < 2; ++par) {
        pos_[par].assign(packed_ ? n : 0, Packed4{});
        vel_[par].assign(packed_ ? n : 0, Packed8{});
        flags_[par].assign(static_cast<std::size_t>(threads_), Flags{});
    }
    collect_.assign(static_cast<std::size_t>(chunks()), CollectSums{});
    pair_store_.assign(static_cast<std::size_t>(threads_), PairStoreBlock{});
    if (s_.id.size() != n) {
        s_.id.resize(n);
        for (std::size_t p = 0; p < n; ++p) s_.id[p] = static_cast<std::uint32_t>(p);
    }
    nl_.configure(st_.box, cp_.cutoff(), skin_, true);
    // The contact list's skin must leave the outer list a margin (small boxes shrink it).
    skin_in_ = std::min(skin_in_, 0.5 * nl_.skin());
    cl_.configure(block_, history_);
    sort_particles(0);
    rebuild_list();
    (this->*init_forces_)();
}

// Renumbers the particles in cell order (z-major) when the list is rebuilt. Contiguous index
// blocks are then slabs in z: each thread's particles interact mostly with its own (few pairs
// cross a block, so little data moves between cores), and partners are close in memory.
// Small systems (all arrays in L1) keep their numbering. Deterministic: a function of the
// positions at the (deterministic) rebuild steps, so restarts stay bit-exact.
void Engine::sort_particles(int parity) {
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
        sorted_history_ = cl_.history_entries();
        return;
    }
    std::vector<std::uint32_t> inv(n);
    for (std::size_t q = 0; q < n; ++q) inv[order[q]] = static_cast<std::uint32_t>(q);
    for (auto h : cl_.history_entries()) {
        // xi is seen from row_of(a, b); under the new numbering the row may be the other one.
        const std::uint32_t row = NeighborList::row_of(h.a, h.b);
        const std::uint32_t a = inv[h.a], b = inv[h.b], new_row_owner = inv[row];
        h.a = std::min(a, b);
        h.b = std::max(a, b);
        if (NeighborList::row_of(h.a, h.b) != new_row_owner)
            for (double& x : h.xi) x = -x;
        sorted_history_.push_back(h);
    }
    auto permute = [&](auto& v) {
        auto copy = v;
        for (std::size_t q = 0; q < n; ++q) v[q] = copy[order[q]];
    };
    for (auto* v : {&s_.x, &s_.y, &s_.z, &s_.vx, &s_.vy, &s_.vz, &s_.wx, &s_.wy, &s_.wz, &fx_, &fy_,
                    &fz_, &tx_, &ty_, &tz_, &pvx_})
        permute(*v);
    if (gas_on_) gas_.permute_particles(order);  // the deposit of this step came first
    if (s_.id.size() == n) permute(s_.id);
    for (std::size_t p = 0; p < n; ++p) pack(parity, p);
}

void Engine::rebuild_list() {
    nl_.build(s_, st_.box);
    const double range = cp_.cutoff() + skin_in_;
    for (std::size_t p = 0; p < s_.size(); ++p) pack(static_cast<int>(st_.step & 1), p);
    const ContactList::Positions xyz = positions(static_cast<int>(st_.step & 1));
    // No history is carried: the lists are built for a new state (the start, or a restored
    // checkpoint whose history is set afterwards); a carried entry would be another state's.
    if (st_.box.shear_rate != 0.0) {
        cl_.build_all<true>(nl_, xyz, st_.box, range, false);
    } else {
        cl_.build_all<false>(nl_, xyz, st_.box, range, false);
    }
    st_.moved = st_.offset_moved = st_.moved_in = st_.offset_moved_in = 0.0;
}

void Engine::step(long long n, bool collect, bool pairs) {
    if (n > 0) (this->*run_)(n, collect, pairs);
}

template <class P>
void Engine::initial_forces_impl() {
    const int par = static_cast<int>(st_.step & 1);
    auto body = [&](int tid) { compute_forces<P, false, false>(tid, par, st_.box, false); };
    run_parallel(threads_, body);
    for (const auto& f : flags_[par]) {
        if (f.worst_overlap > 0.5 || f.gas_bad) report_blow_up(st_.step);
    }
}

template <class P>
void Engine::run_steps(long long n, bool collect, bool pairs) {
    Local shared = st_;
    auto body = [&](int tid) {
        Local L = shared;
        for (long long k = 0; k < n; ++k) {
            const bool ok = (collect && k == n - 1) ? one_step<P, true>(tid, L, pairs)
                                                    : one_step<P, false>(tid, L, false);
            if (!ok) break;
        }
        if (tid == 0) shared = L;
    };
    run_parallel(threads_, body);
    st_ = shared;
    // Blow-ups: a bad speed stops the step it was found in; an overlap or a bad phi is found
    // in a force pass and stops the run at the next step's check (or here).
    for (int par = 0; par < 2; ++par)
        for (const auto& f : flags_[par])
            if (f.bad_particle >= 0 || f.worst_overlap > 0.5 || f.gas_bad)
                report_blow_up(flag_step_[par]);
    if (collect) {
        virial_.fill(0.0);
        potential_ = 0.0;
        pairs_out_.clear();
        for (auto& c : collect_) {
            for (int k = 0; k < 9; ++k) virial_[k] += c.virial[k];
            potential_ += c.potential;
            pairs_out_.insert(pairs_out_.end(), c.pairs.begin(), c.pairs.end());
        }
    }
}

// One velocity-Verlet step on thread tid (every thread of the team calls it). Returns false
// (in every thread alike) when a blow-up was found; the caller then reports it.
template <class P, bool Collect>
bool Engine::one_step(int tid, Local& L, bool pairs) {
    const std::size_t b = block_[static_cast<std::size_t>(tid)],
                      e = block_[static_cast<std::size_t>(tid) + 1];
    const double dt = dt_, hdm = 0.5 * dt / kMass, hdi = 0.5 * dt / kInertia;
    if constexpr (P::shear) {
        // The upper image moves by shear_rate L_y dt in x.
        const double d = L.box.jump() * dt;
        L.box.offset += d;
        L.box.offset -= L.box.lx * std::floor(L.box.offset / L.box.lx);
        L.offset_moved += std::fabs(d);
        L.offset_moved_in += std::fabs(d);
    }
    ++L.step;
    const int par = static_cast<int>(L.step & 1);
    const bool gas_now = gas_every_ == 1 || (L.step - 1) % gas_every_ == 0;

    if (tid == 0) flag_step_[par] = L.step;
    {
        // First half-kick and drift (raw local pointers: the loop must not reload the
        // vectors' data pointers after each store).
        const PeriodicBox box = L.box;
        const double v_bound2 = v_bound2_;
        double max_v2 = 0.0;
        long long bad = -1;
        double* __restrict px = s_.x.data();
        double* __restrict py = s_.y.data();
        double* __restrict pz = s_.z.data();
        double* __restrict vx = s_.vx.data();
        double* __restrict vy = s_.vy.data();
        double* __restrict vz = s_.vz.data();
        double* __restrict wx = s_.wx.data();
        double* __restrict wy = s_.wy.data();
        double* __restrict wz = s_.wz.data();
        const double* __restrict fx = fx_.data();
        const double* __restrict fy = fy_.data();
        const double* __restrict fz = fz_.data();
        const double* __restrict tx = tx_.data();
        const double* __restrict ty = ty_.data();
        const double* __restrict tz = tz_.data();
        Packed4* __restrict pos = pos_[par].data();
        Packed8* __restrict vel = vel_[par].data();
        const bool packed = packed_;
        if (!P::shear && !packed) {
            // The same arithmetic without branches, so the compiler vectorizes it: a particle
            // moves less than 0.1 d_p per step unless the step is flagged bad, so one
            // subtraction or addition of L wraps it (the third test: c + L can round to L).
            const double lx = box.lx, ly = box.ly, lz = box.lz;
            int any_bad = 0;
            auto wrap1 = [](double c, double l) {
                c -= c >= l ? l : 0.0;
                c += c < 0.0 ? l : 0.0;
                return c - (c >= l ? l : 0.0);
            };
#pragma omp simd reduction(max : max_v2) reduction(| : any_bad)
            for (std::size_t p = b; p < e; ++p) {
                const double ux = vx[p] + fx[p] * hdm, uy = vy[p] + fy[p] * hdm,
                             uz = vz[p] + fz[p] * hdm;
                if constexpr (P::torque) {
                    wx[p] += tx[p] * hdi;
                    wy[p] += ty[p] * hdi;
                    wz[p] += tz[p] * hdi;
                }
                const double v2 = ux * ux + uy * uy + uz * uz;
                max_v2 = std::max(max_v2, v2);
                any_bad |= !(v2 <= v_bound2) ? 1 : 0;
                px[p] = wrap1(px[p] + ux * dt, lx);
                py[p] = wrap1(py[p] + uy * dt, ly);
                pz[p] = wrap1(pz[p] + uz * dt, lz);
                vx[p] = ux;
                vy[p] = uy;
                vz[p] = uz;
            }
            if (any_bad) {
                for (std::size_t p = b; p < e && bad < 0; ++p) {
                    const double v2 = vx[p] * vx[p] + vy[p] * vy[p] + vz[p] * vz[p];
                    if (!(v2 <= v_bound2)) bad = static_cast<long long>(p);
                }
                for (std::size_t p = b; p < e; ++p) {  // far outside: only after a blow-up
                    double dummy = 0.0;
                    box.wrap(px[p], py[p], pz[p], dummy);
                }
            }
        }
        for (std::size_t p = b; p < e && (P::shear || packed); ++p) {
            double ux = vx[p] + fx[p] * hdm, uy = vy[p] + fy[p] * hdm, uz = vz[p] + fz[p] * hdm;
            double ox = wx[p], oy = wy[p], oz = wz[p];
            if constexpr (P::torque) {
                ox += tx[p] * hdi;
                oy += ty[p] * hdi;
                oz += tz[p] * hdi;
                wx[p] = ox;
                wy[p] = oy;
                wz[p] = oz;
            }
            double x = px[p] + ux * dt, y = py[p] + uy * dt, z = pz[p] + uz * dt;
            const double v2 = ux * ux + uy * uy + uz * uz;
            max_v2 = std::max(max_v2, v2);
            if (!(v2 <= v_bound2) && bad < 0) bad = static_cast<long long>(p);
            box.wrap(x, y, z, ux);
            px[p] = x;
            py[p] = y;
            pz[p] = z;
            vx[p] = ux;
            vy[p] = uy;
            vz[p] = uz;
            if (packed) {
                pos[p] = Packed4{{x, y, z, 0.0}};
                vel[p] = Packed8{{ux, uy, uz, ox, oy, oz, 0.0, 0.0}};
            }
        }
        Flags& fl = flags_[par][static_cast<std::size_t>(tid)];
        fl.max_v2 = max_v2;
        fl.bad_particle = bad;
    }
    // The gas deposit needs only this thread's particles: done here, the barrier below also
    // completes the grid (a renumbering after it carries the per-particle filter weights).
    if constexpr (P::gas) gas_deposit<P>(tid, L.box, gas_now);
#pragma omp barrier
    // Every thread takes the same decisions from the same flags. The displacement bound since
    // a build is the sum over steps of the largest speed times dt (no per-particle arrays; it
    // overestimates the largest displacement only a little, the fastest particles stay fast).
    double v2 = 0.0;
    bool stop = false;
    for (const auto& f : flags_[par]) {
        v2 = std::max(v2, f.max_v2);
        stop = stop || f.bad_particle >= 0;
    }
    for (const auto& f : flags_[par ^ 1]) stop = stop || f.worst_overlap > 0.5 || f.gas_bad;
    if (stop) return false;
    const double move = std::sqrt(v2) * dt;
    const double range = cp_.cutoff() + skin_in_;
    if (nl_.needs_rebuild(L.moved + move + 0.5 * skin_in_, L.offset_moved)) {
        // Outer list (renumbering the particles first), then every block of the contact list
        // with the history carried over through the renumbering.
#pragma omp single
        sort_particles(par);
        nl_.build_threaded(s_, L.box, tid, threads_);  // all threads take part
        cl_.build_block<P::shear>(tid, nl_, positions(par), L.box, range, false);
        cl_.set_history(tid, sorted_history_);
        L.moved = L.offset_moved = L.moved_in = L.offset_moved_in = 0.0;
    } else {
        L.moved += move;
        if (2.0 * (L.moved_in + move) + L.offset_moved_in > skin_in_) {
            cl_.build_block<P::shear>(tid, nl_, positions(par), L.box, range, true);
            L.moved_in = L.offset_moved_in = 0.0;
        } else {
            L.moved_in += move;
        }
    }
    compute_forces<P, Collect, true>(tid, par, L.box, pairs, gas_now);
    return true;
}

// The gas deposit of this thread's chunks (with shear, of the peculiar velocity: the gas shares
// the Lees-Edwards mean flow, so the drag acts on v - u_mean).
// deposit false (a step between gas passes): only the peculiar velocity, which the gas force
// uses.
template <class P>
void Engine::gas_deposit(int tid, const PeriodicBox& box, bool deposit) {
    const double* gvx = s_.vx.data();
    if constexpr (P::shear) {
        const std::size_t b = block_[static_cast<std::size_t>(tid)],
                          e = block_[static_cast<std::size_t>(tid) + 1];
        for (std::size_t p = b; p < e; ++p) pvx_[p] = s_.vx[p] - box.mean_flow_x(s_.y[p]);
        gvx = pvx_.data();
    }
    if (!deposit) return;
    for (int c = first_chunk(tid); c < first_chunk(tid + 1); ++c) {
        const auto cu = static_cast<std::size_t>(c);
        gas_.deposit(chunk_[cu], chunk_[cu + 1], c, s_.z.data(), gvx, s_.vy.data(), s_.vz.data());
    }
}

// Forces F(t + dt) on this thread's particles from the packed copies of step parity `parity`
// (pairs from the contact list, gravity, gas), and with Kick the second half-kick. box: the
// thread's own copy (st_.box is written back only after the region).
template <class P, bool Collect, bool Kick>
void Engine::compute_forces(int tid, int parity, const PeriodicBox& box, bool pairs, bool gas_now) {
    const std::size_t n = s_.size();
    const std::size_t b = block_[static_cast<std::size_t>(tid)],
                      e = block_[static_cast<std::size_t>(tid) + 1];
    const int c0 = first_chunk(tid), c1 = first_chunk(tid + 1);
    ParticleState& s = s_;
    Flags& fl = flags_[parity][static_cast<std::size_t>(tid)];
    const double dt = dt_, hdm = 0.5 * dt / kMass, hdi = 0.5 * dt / kInertia;
    const double weight = kMass * gravity_;
    bool gas_bad = false;
    const double* gvx = s.vx.data();
    if constexpr (P::gas) {
        if constexpr (P::shear) gvx = pvx_.data();
        // In a step the drift deposited already, before the step's first barrier.
        if constexpr (!Kick) {
            gas_deposit<P>(tid, box);
#pragma omp barrier
        }
        if (gas_now) {
            gas_.finish_grid(chunks(), tid);
            for (int c = c0; c < c1; ++c)
                if (!gas_.particle_pass(chunk_[static_cast<std::size_t>(c)],
                                        chunk_[static_cast<std::size_t>(c) + 1], c, tid, gvx,
                                        s.vy.data(), s.vz.data()))
                    gas_bad = true;
        } else {
            for (int c = c0; c < c1; ++c)
                gas_.held_pass(chunk_[static_cast<std::size_t>(c)],
                               chunk_[static_cast<std::size_t>(c) + 1], c, gvx, s.vy.data(),
                               s.vz.data());
        }
    }

    // Pair loop over this thread's rows of the contact list (PotentialPair<ContactEvaluator>).
    // Collect sums per chunk (the chunk of the row's particle), added in chunk order: the
    // stress does not depend on the thread count either.
    std::size_t chunk = static_cast<std::size_t>(c0);
    CollectSums* col = nullptr;
    if constexpr (Collect) {
        for (int c = c0; c < c1; ++c) {
            auto& cs = collect_[static_cast<std::size_t>(c)];
            cs.virial.fill(0.0);
            cs.potential = 0.0;
            cs.pairs.clear();
        }
        col = &collect_[chunk];
    }
    const typename P::Evaluator eval{cp_, dt_};
    const double cut = cp_.cutoff(), cut2 = cut * cut;
    double worst_overlap = 0.0;
    std::uint32_t worst_i = 0, worst_j = 0;
    const std::uint32_t* partner = cl_.partner(tid);
    double* hist = P::history ? cl_.xi(tid) : nullptr;
    // Positions and half-step velocities: the packed parity copies (threads), or the particle
    // arrays themselves (one thread: nothing else writes them during the loop).
    const ContactList::Positions X = positions(parity);
    const double *vxp = s.vx.data(), *vyp = s.vy.data(), *vzp = s.vz.data();
    const double *wxp = s.wx.data(), *wyp = s.wy.data(), *wzp = s.wz.data();
    std::size_t vs = 1;
    if (packed_) {
        const double* v = vel_[parity].data()->v;
        vxp = v;
        vyp = v + 1;
        vzp = v + 2;
        wxp = v + 3;
        wyp = v + 4;
        wzp = v + 5;
        vs = 8;
    }
    double* __restrict fxa = fx_.data();
    double* __restrict fya = fy_.data();
    double* __restrict fza = fz_.data();
    double* __restrict txa = tx_.data();
    double* __restrict tya = ty_.data();
    double* __restrict tza = tz_.data();
    for (std::size_t p = b; p < e; ++p) fxa[p] = fya[p] = fza[p] = txa[p] = tya[p] = tza[p] = 0.0;
    const std::uint32_t* row = cl_.row(tid);
    const std::size_t entries = cl_.entries(tid);
    const std::uint32_t* mirror = cl_.mirror(tid);
    std::vector<PairStore>& store_v = pair_store_[static_cast<std::size_t>(tid)].v;
    if (store_v.size() < entries) store_v.resize(entries + entries / 4 + 16);
    PairStore* __restrict store = store_v.data();
    // Entries are sorted by row, then partner: each particle's force is summed in partner
    // order, as a loop over its row would. A pair whose rows are both in this block is
    // evaluated once, at its entry (j, i) with j < i (row j comes first), and read back at
    // (i, j): force negated, torque equal, history negated (exactly what evaluating (i, j)
    // would give: the contact law is antisymmetric bit for bit, dem/contact_list.hpp). Pairs
    // across blocks are evaluated on both sides, as before.
    for (std::size_t k = 0; k < entries; ++k) {
        const std::uint32_t i = row[k], j = partner[k];
        if (const std::uint32_t m = mirror[k]; m != ContactList::kNoMirror) {
            const PairStore& r = store[m];
            if constexpr (P::history) {
                double* h = hist + 3 * k;
                if (r.in) {
                    const double* hm = hist + 3 * static_cast<std::size_t>(m);
                    h[0] = -hm[0];
                    h[1] = -hm[1];
                    h[2] = -hm[2];
                } else if (h[0] != 0.0 || h[1] != 0.0 || h[2] != 0.0) {
                    h[0] = h[1] = h[2] = 0.0;
                }
            }
            if (!r.in) continue;
            fxa[i] += -r.fx;
            fya[i] += -r.fy;
            fza[i] += -r.fz;
            if constexpr (P::torque) {
                txa[i] += r.tx;
                tya[i] += r.ty;
                tza[i] += r.tz;
            }
            // Its overlap was seen at (j, i); the stress and the pairs count j < i only.
            continue;
        }
        const std::size_t pi = i * X.stride, pj = j * X.stride;
        double dx = X.x[pi] - X.x[pj], dy = X.y[pi] - X.y[pj], dz = X.z[pi] - X.z[pj];
        const double jump = box.minimum_image<P::shear>(dx, dy, dz);
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= cut2) {
            if constexpr (P::history) {
                // Out of range: a contact that opened this step loses its history.
                double* h = hist + 3 * k;
                if (h[0] != 0.0 || h[1] != 0.0 || h[2] != 0.0) h[0] = h[1] = h[2] = 0.0;
            }
            store[k].in = 0;
            continue;
        }
        const std::size_t vi = i * vs, vj = j * vs;
        double wsx = 0, wsy = 0, wsz = 0;  // w stays as it started without torques
        if constexpr (P::torque) {
            wsx = wxp[vi] + wxp[vj];
            wsy = wyp[vi] + wyp[vj];
            wsz = wzp[vi] + wzp[vj];
        }
        const PairResult r =
            eval(dx, dy, dz, r2, vxp[vi] - vxp[vj] + jump, vyp[vi] - vyp[vj], vzp[vi] - vzp[vj],
                 wsx, wsy, wsz, P::history ? hist + 3 * k : nullptr);
        store[k] = PairStore{r.fx, r.fy, r.fz, r.tx, r.ty, r.tz, 1};
        fxa[i] += r.fx;
        fya[i] += r.fy;
        fza[i] += r.fz;
        if constexpr (P::torque) {
            txa[i] += r.tx;
            tya[i] += r.ty;
            tza[i] += r.tz;
        }
        if (r.overlap > worst_overlap) {
            worst_overlap = r.overlap;
            worst_i = std::min(i, j);
            worst_j = std::max(i, j);
        }
        if constexpr (Collect) {
            // Each pair once (the row of its smaller index).
            if (j > i) {
                while (i >= chunk_[chunk + 1]) col = &collect_[++chunk];
                const double l[3] = {dx, dy, dz}, f[3] = {r.fx, r.fy, r.fz};
                for (int a = 0; a < 3; ++a)
                    for (int c = 0; c < 3; ++c) col->virial[3 * a + c] += l[a] * f[c];
                if (r.overlap > 0.0) {
                    col->potential += eval.normal.energy(r.overlap);
                    if constexpr (P::history) {
                        col->potential += eval.tangential.energy(hist + 3 * k);
                    }
                }
                if (pairs) {
                    col->pairs.push_back(
                        PairForce{i, j, {dx, dy, dz}, {r.fx, r.fy, r.fz}, r.overlap > 0.0});
                }
            }
        }
    }
    fl.worst_overlap = worst_overlap;
    fl.worst_i = worst_i;
    fl.worst_j = worst_j;
    fl.gas_bad = gas_bad;
    if constexpr (P::gas) {
#pragma omp barrier
        gas_.solve_superficial_velocity(chunks(), tid, static_cast<double>(n) * kMass * gravity_);
        gas_.add_forces(b, e, tid, gvx, s.vy.data(), s.vz.data(), fxa, fya, fza);
    }
    // Gravity, then the second half-kick with F(t + dt). Other threads read this thread's
    // velocities only before the gas barrier or from the packed copies.
    for (std::size_t p = b; p < e; ++p) {
        fza[p] -= weight;
        if constexpr (Kick) {
            s.vx[p] += fxa[p] * hdm;
            s.vy[p] += fya[p] * hdm;
            s.vz[p] += fza[p] * hdm;
            if constexpr (P::torque) {
                s.wx[p] += txa[p] * hdi;
                s.wy[p] += tya[p] * hdi;
                s.wz[p] += tza[p] * hdi;
            }
        }
    }
}

void Engine::report_blow_up(long long step) const {
    BlowUp b;
    b.step = step;
    b.t = time();
    b.dt = dt_;
    const auto& flags = flags_[step & 1];
    for (const auto& t : flags) {
        if (t.bad_particle >= 0) {
            const auto p = static_cast<std::size_t>(t.bad_particle);
            b.cause = BlowUp::Cause::Speed;
            b.particle = p;
            b.speed = std::sqrt(s_.vx[p] * s_.vx[p] + s_.vy[p] * s_.vy[p] + s_.vz[p] * s_.vz[p]);
            throw_blow_up(b);
        }
    }
    for (const auto& t : flags) {
        if (t.worst_overlap > 0.5) {
            b.cause = BlowUp::Cause::Overlap;
            b.i = t.worst_i;
            b.j = t.worst_j;
            b.overlap = t.worst_overlap;
            throw_blow_up(b);
        }
    }
    for (const auto& t : flags) {
        if (t.gas_bad) {
            b.cause = BlowUp::Cause::PhiOne;
            throw_blow_up(b);
        }
    }
    throw_blow_up(b);  // Cause::Unknown
}

BoxStats Engine::stats() const {
    return box_stats(s_, st_.box, virial_, potential_);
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
    snap.history = cl_.history_entries();
    snap.offset = st_.box.offset;
    snap.u_sup = superficial_velocity_vector();
    snap.step = st_.step;
    snap.moved = st_.moved;
    snap.offset_moved = st_.offset_moved;
    return snap;
}

void Engine::restore(const Snapshot& snap) {
    if (snap.particles.size() != s_.size()) {
        throw RunError("checkpoint holds " + std::to_string(snap.particles.size()) +
                       " particles, the scene " + std::to_string(s_.size()));
    }
    // A run with dem.coupling_steps = k writes checkpoints only at a cycle's end; one written
    // inside a cycle (another k, or 1 and a stop signal) has no held coefficients to go on with.
    if (gas_on_ && snap.step % gas_every_ != 0) {
        throw RunError(
            "checkpoint at step " + std::to_string(snap.step) +
            " lies inside a gas cycle of dem.coupling_steps = " + std::to_string(gas_every_) +
            " (not a multiple of it): resume with the dem.coupling_steps it was "
            "written with");
    }
    s_ = snap.particles;
    fx_ = snap.fx;
    fy_ = snap.fy;
    fz_ = snap.fz;
    tx_ = snap.tx;
    ty_ = snap.ty;
    tz_ = snap.tz;
    st_.box.offset = snap.offset;
    if (gas_on_) gas_.set_superficial_velocity(snap.u_sup);
    st_.step = snap.step;
    if (s_.id.size() != s_.size()) {
        s_.id.resize(s_.size());
        for (std::size_t p = 0; p < s_.size(); ++p) s_.id[p] = static_cast<std::uint32_t>(p);
    }
    // A list for the restored positions (no renumbering here: the next rebuild, and its sort,
    // happen at the same step as in the uninterrupted run because the bookkeeping is restored).
    rebuild_list();
    for (int t = 0; t < cl_.blocks(); ++t) cl_.set_history(t, snap.history);
    st_.moved = snap.moved;
    st_.offset_moved = snap.offset_moved;
}

}  // namespace bedwave::dem
