// The ensemble average in the co-travelling frame (wave.hpp): choose each realization's
// segment and mode, fold every used snapshot onto one wavelength with its own phase, pool the
// statistics, then derive du_z/dz, the branches and the summary.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <span>
#include <string>
#include <utility>

#include "core/errors.hpp"
#include "core/statistics.hpp"
#include "core/wave_shape.hpp"
#include "dem/wave.hpp"

namespace bedwave::dem {

namespace {

using F = CoarseField;
constexpr double nan_value = std::numeric_limits<double>::quiet_NaN();
constexpr double two_pi = 2.0 * std::numbers::pi;

// Welford running mean/variance per point, skipping non-finite values (one pass, and
// deterministic, so a restored run reproduces the same bits).
struct RunningStats {
    std::vector<double> mean, m2;
    std::vector<std::size_t> count;
    explicit RunningStats(std::size_t n = 0) : mean(n, 0.0), m2(n, 0.0), count(n, 0) {}
    void add(const std::vector<double>& x) {
        for (std::size_t m = 0; m < x.size(); ++m) {
            if (!std::isfinite(x[m])) continue;
            ++count[m];
            const double d = x[m] - mean[m];
            mean[m] += d / static_cast<double>(count[m]);
            m2[m] += d * (x[m] - mean[m]);
        }
    }
    // Chan et al.'s pairwise combination: the statistics of the union of both sample sets.
    void merge(const RunningStats& o) {
        for (std::size_t m = 0; m < mean.size(); ++m) {
            if (o.count[m] == 0) continue;
            const double na = static_cast<double>(count[m]), nb = static_cast<double>(o.count[m]);
            const double n = na + nb, d = o.mean[m] - mean[m];
            mean[m] += d * nb / n;
            m2[m] += o.m2[m] + d * d * na * nb / n;
            count[m] += o.count[m];
        }
    }
    FieldStats stats() const {
        FieldStats s;
        s.mean.assign(mean.size(), nan_value);
        s.std.assign(mean.size(), nan_value);
        for (std::size_t m = 0; m < mean.size(); ++m) {
            if (count[m] > 0) s.mean[m] = mean[m];
            if (count[m] > 1) s.std[m] = std::sqrt(m2[m] / static_cast<double>(count[m] - 1));
        }
        return s;
    }
};

// The z-mean of slot `sl` of a stored snapshot over its finite values (NaN: none finite).
double box_mean(const WaveAnalyzer::Record& r, int sl, std::size_t M) {
    double acc = 0.0;
    std::size_t cnt = 0;
    for (std::size_t k = 0; k < M; ++k) {
        const double v = r.fields[static_cast<std::size_t>(sl) * M + k];
        if (std::isfinite(v)) {
            acc += v;
            ++cnt;
        }
    }
    return cnt > 0 ? acc / static_cast<double>(cnt) : nan_value;
}

}  // namespace

int slot_in(const std::vector<int>& slots, CoarseField f) {
    const auto it = std::find(slots.begin(), slots.end(), static_cast<int>(f));
    return it == slots.end() ? -1 : static_cast<int>(it - slots.begin());
}

double interp_periodic(const double* f, const CoarseGrid& g, double x) {
    double u = std::fmod(x, g.length);
    if (u < 0.0) u += g.length;
    u /= g.spacing;
    int k0 = static_cast<int>(std::floor(u));
    const double a = u - k0;
    k0 %= g.points;
    if (a == 0.0) return f[k0];
    return (1.0 - a) * f[k0] + a * f[(k0 + 1) % g.points];
}

namespace {

// Central differences on a periodic profile of spacing h.
std::vector<double> periodic_derivative(const std::vector<double>& u, double h) {
    const std::size_t n = u.size();
    std::vector<double> d(n);
    for (std::size_t m = 0; m < n; ++m) d[m] = (u[(m + 1) % n] - u[(m + n - 1) % n]) / (2.0 * h);
    return d;
}

// The snapshots [first, last) of one realization that are averaged, and their mode.
struct Segment {
    std::size_t first = 0, last = 0;
    int mode = 0;
    bool mode_changed = false;
    bool count_disagrees = false;
    bool empty() const { return last <= first; }
};

// All snapshots when every window has the same mode; otherwise (coarsening) only the trailing
// windows with the final mode, so the average never mixes two wave trains.
Segment choose_segment(const WaveAnalyzer& a) {
    Segment seg;
    const auto windows = a.average_windows();
    seg.last = a.average_records().size();
    if (windows.empty()) return seg;
    std::size_t w = windows.size();
    while (w > 0 && windows[w - 1].mode == windows.back().mode) --w;
    seg.mode_changed = w > 0;
    seg.first = w * static_cast<std::size_t>(a.options().snapshots_per_window());
    const ModeWindow d = decide_mode(a.average_records(), seg.first, seg.last);
    seg.mode = d.mode;
    seg.count_disagrees = d.count_disagrees;
    return seg;
}

// The mode most realizations chose; a tie goes to the mode with more snapshots to average
// (then to the first seen), 0 if none has snapshots. (With two realizations in two states, the
// first seen used to win the tie: a realization that flickered between one and two voids and
// offered its last 100 time units outvoted one that held one void for 1000, bos at Bo = 1.)
int majority_mode(const std::vector<Segment>& segs) {
    std::map<int, std::pair<int, std::size_t>> votes;  // mode -> (realizations, snapshots)
    for (const auto& s : segs)
        if (!s.empty()) {
            ++votes[s.mode].first;
            votes[s.mode].second += s.last - s.first;
        }
    int k = 0;
    std::pair<int, std::size_t> best{0, 0};
    for (const auto& s : segs)
        if (!s.empty() && votes[s.mode] > best) {
            best = votes[s.mode];
            k = s.mode;
        }
    return k;
}

// The co-travelling grid: Ml points on one wavelength, spacing close to the fine grid's.
struct FoldGrid {
    int k = 1;
    double lambda = 0.0;
    int points = 0;
    double h = 0.0;
};

FoldGrid fold_grid(const CoarseGrid& g, int k) {
    FoldGrid f;
    f.k = k;
    f.lambda = g.length / k;
    f.points = std::max(2, static_cast<int>(std::lround(f.lambda / g.spacing)));
    f.h = f.lambda / f.points;
    return f;
}

// Phase theta = arg c_k of each snapshot in the segment, unwrapped along time.
std::vector<PhasePoint> phase_series(const WaveAnalyzer& a, const Segment& seg, int slot_phi,
                                     int k) {
    const auto M = static_cast<std::size_t>(a.grid().points);
    const auto& rec = a.average_records();
    std::vector<PhasePoint> out;
    for (std::size_t q = seg.first; q < seg.last; ++q) {
        const std::span<const double> phi(rec[q].fields.data() + slot_phi * M, M);
        const double th = std::arg(mode_coefficient(phi, k));
        double un = th;
        if (!out.empty()) {
            const double d = th - out.back().theta;
            un = out.back().theta_unwrapped + d - two_pi * std::nearbyint(d / two_pi);
        }
        out.push_back({rec[q].t, th, un});
    }
    return out;
}

// Everything pooled over the used snapshots of all realizations.
struct Pool {
    Pool(const WaveAnalyzer& ref, const FoldGrid& fg)
        : grid(ref.grid()),
          fold(fg),
          slots(ref.slots()),
          stats(slots.size(), RunningStats(static_cast<std::size_t>(fg.points))),
          dudz(static_cast<std::size_t>(fg.points)),
          ratio(static_cast<std::size_t>(fg.points)),
          spectrum(static_cast<std::size_t>(ref.max_mode()), 0.0),
          snap(slots.size(), std::vector<double>(static_cast<std::size_t>(fg.points))) {}

    int slot_of(F f) const { return slot_in(slots, f); }

    // Regression of the unwrapped phase on t with an own intercept per realization, so the
    // pooled slope is the common d theta/dt.
    void add_phase(const std::vector<PhasePoint>& p) {
        double tm = 0.0, thm = 0.0;
        for (const auto& x : p) {
            tm += x.t;
            thm += x.theta_unwrapped;
        }
        tm /= static_cast<double>(p.size());
        thm /= static_cast<double>(p.size());
        for (const auto& x : p) {
            sxy += (x.t - tm) * (x.theta_unwrapped - thm);
            sxx += (x.t - tm) * (x.t - tm);
        }
    }

    // Folds one snapshot: the field at xi is the mean over the k copies at
    // xi + z_w + j lambda, with z_w = -theta lambda/(2 pi).
    void add_snapshot(const WaveAnalyzer::Record& r, double theta) {
        const auto M = static_cast<std::size_t>(grid.points);
        const double zw = -theta * fold.lambda / two_pi;
        for (std::size_t sl = 0; sl < slots.size(); ++sl) {
            const double* f = r.fields.data() + sl * M;
            for (int m = 0; m < fold.points; ++m) {
                double v = 0.0;
                for (int j = 0; j < fold.k; ++j)
                    v += interp_periodic(f, grid, m * fold.h + zw + j * fold.lambda);
                snap[sl][static_cast<std::size_t>(m)] = v / fold.k;
            }
            stats[sl].add(snap[sl]);
        }
        const int s_uz = slot_of(F::u_z), s_T = slot_of(F::T);
        if (s_uz >= 0) {
            const auto d = periodic_derivative(snap[static_cast<std::size_t>(s_uz)], fold.h);
            dudz.add(d);
            if (s_T >= 0) {
                const auto& T = snap[static_cast<std::size_t>(s_T)];
                std::vector<double> q(d.size());
                for (std::size_t m = 0; m < d.size(); ++m)
                    q[m] = T[m] > 0.0 ? d[m] / std::sqrt(T[m]) : nan_value;
                ratio.add(q);
            }
        }
        for (std::size_t n = 0; n < spectrum.size(); ++n) spectrum[n] += r.spectrum[n];
        // Box means of this snapshot: the z-mean of the lab-frame profiles.
        const F box_fields[3] = {F::phi, F::T, F::pressure};
        for (int b = 0; b < 3; ++b) {
            const int sl = slot_of(box_fields[b]);
            if (sl < 0) continue;
            const double v = box_mean(r, sl, M);
            if (std::isfinite(v)) {
                box_sum[b] += v;
                ++box_count[b];
            }
        }
        ++snapshots;
        t_begin = std::min(t_begin, r.t);
        t_end = std::max(t_end, r.t);
    }

    // The union of two pools' snapshots (the phase regression is set by the caller).
    void merge(const Pool& o) {
        for (std::size_t sl = 0; sl < stats.size(); ++sl) stats[sl].merge(o.stats[sl]);
        dudz.merge(o.dudz);
        ratio.merge(o.ratio);
        for (std::size_t n = 0; n < spectrum.size(); ++n) spectrum[n] += o.spectrum[n];
        for (int b = 0; b < 3; ++b) {
            box_sum[b] += o.box_sum[b];
            box_count[b] += o.box_count[b];
        }
        snapshots += o.snapshots;
        t_begin = std::min(t_begin, o.t_begin);
        t_end = std::max(t_end, o.t_end);
    }

    CoarseGrid grid;
    FoldGrid fold;
    std::vector<int> slots;
    std::vector<RunningStats> stats;
    RunningStats dudz, ratio;
    std::vector<double> spectrum;
    std::vector<std::vector<double>> snap;  // the current folded snapshot, per slot
    double sxy = 0.0, sxx = 0.0;
    double box_sum[3] = {0, 0, 0};
    std::size_t box_count[3] = {0, 0, 0};
    std::size_t snapshots = 0;
    double t_begin = std::numeric_limits<double>::infinity();
    double t_end = -std::numeric_limits<double>::infinity();
};

void fill_profiles(const Pool& pool, const RdfParams& rp, WaveProfiles& prof) {
    prof.snapshots = pool.snapshots;
    prof.z.resize(static_cast<std::size_t>(pool.fold.points));
    for (std::size_t m = 0; m < prof.z.size(); ++m)
        prof.z[m] = static_cast<double>(m) * pool.fold.h;
    const std::pair<F, FieldStats*> table[] = {
        {F::phi, &prof.phi},           {F::u_x, &prof.u_x},
        {F::u_y, &prof.u_y},           {F::u_z, &prof.u_z},
        {F::upec_x, &prof.upec_x},     {F::T, &prof.T},
        {F::T_xx, &prof.T_xx},         {F::T_yy, &prof.T_yy},
        {F::T_zz, &prof.T_zz},         {F::T_xy, &prof.T_xy},
        {F::T_xz, &prof.T_xz},         {F::T_yz, &prof.T_yz},
        {F::sigma_xx, &prof.sigma_xx}, {F::sigma_yy, &prof.sigma_yy},
        {F::sigma_zz, &prof.sigma_zz}, {F::sigma_xy, &prof.sigma_xy},
        {F::sigma_xz, &prof.sigma_xz}, {F::sigma_yz, &prof.sigma_yz},
        {F::pressure, &prof.pressure}, {F::g_contact, &prof.g_contact}};
    for (const auto& [f, dst] : table) {
        const int sl = pool.slot_of(f);
        if (sl >= 0) *dst = pool.stats[static_cast<std::size_t>(sl)].stats();
    }
    const int s_norm = pool.slot_of(F::rdf_norm);
    if (s_norm >= 0) {
        // Mean RDF = pooled shell counts / pooled normalisation (the mean of per-snapshot
        // ratios is biased where counts are small); its std stays the per-snapshot one.
        const F shell_fields[rdf_max_shells] = {F::rdf_s1, F::rdf_s2, F::rdf_s3, F::rdf_s4,
                                                F::rdf_s5};
        const auto& norm = pool.stats[static_cast<std::size_t>(s_norm)].mean;
        const auto S = static_cast<std::size_t>(rp.shells);
        prof.g_shells.assign(S, std::vector<double>(prof.z.size(), nan_value));
        for (std::size_t m = 0; m < prof.z.size(); ++m) {
            std::array<double, rdf_max_shells> gn{};
            gn.fill(nan_value);
            for (std::size_t sh = 0; sh < S; ++sh) {
                const auto& cnt =
                    pool.stats[static_cast<std::size_t>(pool.slot_of(shell_fields[sh]))].mean;
                if (norm[m] > 0.0)
                    gn[sh] = cnt[m] / (norm[m] * rp.shell_volume(static_cast<int>(sh) + 1));
                prof.g_shells[sh][m] = gn[sh];
            }
            prof.g_contact.mean[m] = rdf_extrapolate_to_contact(gn, rp);
        }
    }
}

// du_z/dz by central differences on the averaged profile (its std from the snapshots), the
// rate (du_z/dz)/sqrt(T) and the branches: compaction where du_z/dz < 0, dilation where > 0,
// neither where |du_z/dz| < 0.02 sqrt(T) (SPEC 2.6).
void fill_derived(const Pool& pool, WaveProfiles& prof) {
    if (prof.u_z.empty()) return;
    prof.dudz = pool.dudz.stats();
    prof.dudz.mean = periodic_derivative(prof.u_z.mean, pool.fold.h);
    if (prof.T.empty()) return;
    prof.dudz_over_sqrtT = pool.ratio.stats();
    prof.branch.assign(prof.z.size(), 0);
    for (std::size_t m = 0; m < prof.z.size(); ++m) {
        const double T = prof.T.mean[m], d = prof.dudz.mean[m];
        prof.dudz_over_sqrtT.mean[m] = T > 0.0 ? d / std::sqrt(T) : nan_value;
        const double band = 0.02 * std::sqrt(std::max(T, 0.0));
        if (std::isfinite(d) && std::abs(d) >= band) prof.branch[m] = d < 0.0 ? -1 : 1;
    }
}

void fill_summary(const Pool& pool, const WaveProfiles& prof, WaveSummary& sum) {
    sum.snapshots_used = pool.snapshots;
    sum.t_used_begin = pool.t_begin;
    sum.t_used_end = pool.t_end;
    sum.waves_in_box = pool.fold.k;
    sum.wavelength = pool.fold.lambda;
    // c = -(lambda/2 pi) d theta/dt, positive = rising.
    sum.speed = pool.sxx > 0.0 ? -(pool.fold.lambda / two_pi) * (pool.sxy / pool.sxx) : nan_value;
    sum.mode_spectrum = pool.spectrum;
    for (double& v : sum.mode_spectrum) v /= static_cast<double>(pool.snapshots);
    const auto& pm = prof.phi.mean;
    sum.phi_max = *std::max_element(pm.begin(), pm.end());
    sum.phi_min = *std::min_element(pm.begin(), pm.end());
    sum.amplitude = sum.phi_max - sum.phi_min;
    sum.phi_plateau = plateau_phi(pm, sum.phi_max);
    sum.plug_fraction = fraction_above(pm, kPlugFractionPhi);
    double std_mean = 0.0;
    for (double s : prof.phi.std) std_mean += s;
    std_mean /= static_cast<double>(prof.phi.std.size());
    // "No wave" when the amplitude is below three times the z-mean of phi_std; a single
    // snapshot has no std (NaN) and so never counts as a wave.
    sum.present = std::isfinite(std_mean) && sum.amplitude >= 3.0 * std_mean;
    double* box_out[3] = {&sum.box_phi, &sum.box_temperature, &sum.box_pressure};
    for (int b = 0; b < 3; ++b)
        *box_out[b] = pool.box_count[b] > 0
                          ? pool.box_sum[b] / static_cast<double>(pool.box_count[b])
                          : nan_value;
}

// Raw sums of the phase regression of one block (t and theta shifted by the realization's
// first point, for round-off), so that a regression over any set of blocks, with an own
// intercept per realization, can be formed afterwards.
struct PhaseSums {
    std::size_t realization = 0;
    double n = 0, st = 0, sth = 0, stt = 0, stth = 0;
    void add(double t, double th) {
        n += 1;
        st += t;
        sth += th;
        stt += t * t;
        stth += t * th;
    }
};

// d theta/dt pooled over the blocks, block b taken count[b] times, an intercept per
// realization.
void phase_regression(const std::vector<PhaseSums>& blocks, const std::vector<int>& count,
                      std::size_t realizations, double& sxy, double& sxx) {
    std::vector<PhaseSums> per(realizations);
    for (std::size_t b = 0; b < blocks.size(); ++b) {
        if (count[b] == 0) continue;
        const double w = count[b];
        PhaseSums& p = per[blocks[b].realization];
        p.n += w * blocks[b].n;
        p.st += w * blocks[b].st;
        p.sth += w * blocks[b].sth;
        p.stt += w * blocks[b].stt;
        p.stth += w * blocks[b].stth;
    }
    sxy = sxx = 0.0;
    for (const auto& p : per) {
        if (p.n < 1) continue;
        sxy += p.stth - p.st * p.sth / p.n;
        sxx += p.stt - p.st * p.st / p.n;
    }
}

// The pool of blocks[b] taken count[b] times, with its phase regression.
Pool pooled(const WaveAnalyzer& ref, const FoldGrid& fold, const std::vector<Pool>& blocks,
            const std::vector<PhaseSums>& phase_blocks, const std::vector<int>& count,
            std::size_t realizations) {
    Pool p(ref, fold);
    for (std::size_t b = 0; b < blocks.size(); ++b)
        for (int c = 0; c < count[b]; ++c) p.merge(blocks[b]);
    phase_regression(phase_blocks, count, realizations, p.sxy, p.sxx);
    return p;
}

// Profiles, derived fields and summary numbers of a pool.
void summarize(const Pool& pool, const RdfParams& rdf, WaveProfiles& prof, WaveSummary& sum) {
    fill_profiles(pool, rdf, prof);
    fill_derived(pool, prof);
    fill_summary(pool, prof, sum);
}

// The headline series of one realization's segment whose correlation sets the block length.
struct HeadlineTau {
    double tau = 0.5;
    std::string series;
    bool converged = true;
    stats::SeriesError slowest;
};

void headline_tau(const WaveAnalyzer& a, const Segment& seg, const std::vector<PhasePoint>& phase,
                  int k, int slot_T, int slot_p, HeadlineTau& h) {
    const auto& rec = a.average_records();
    const auto M = static_cast<std::size_t>(a.grid().points);
    std::vector<std::pair<std::string, std::vector<double>>> series(4);
    series[0].first = "|c_k*|";
    series[1].first = "phase increment";
    series[2].first = "box T";
    series[3].first = "box Tr(sigma)/3";
    for (std::size_t q = seg.first; q < seg.last; ++q) {
        series[0].second.push_back(rec[q].spectrum[static_cast<std::size_t>(k - 1)]);
        if (q > seg.first) {
            series[1].second.push_back(phase[q - seg.first].theta_unwrapped -
                                       phase[q - seg.first - 1].theta_unwrapped);
        }
        const int box_slots[2] = {slot_T, slot_p};
        for (int b = 0; b < 2; ++b)
            if (box_slots[b] >= 0)
                series[static_cast<std::size_t>(2 + b)].second.push_back(
                    box_mean(rec[q], box_slots[b], M));
    }
    for (const auto& [name, x] : series) {
        if (x.size() < 4) continue;
        const stats::SeriesError e = stats::series_error(x);
        h.converged = h.converged && e.converged;
        if (e.tau_int > h.tau) {
            h.tau = e.tau_int;
            h.series = name;
            h.slowest = e;
        }
    }
}

// Standard errors of the summary numbers (kWaveNumbers) from their values over the replicas,
// by `sem` (bootstrap or independent realizations), each times `scale`.
WaveErrors summary_errors(const std::vector<WaveSummary>& reps,
                          double (*sem)(std::span<const double>), double scale = 1.0) {
    WaveErrors e;
    if (reps.size() < 2) return e;
    std::vector<double> v(reps.size());
    for (const auto& w : kWaveNumbers) {
        for (std::size_t j = 0; j < reps.size(); ++j) v[j] = reps[j].*w.value;
        e.*w.sem = sem(v) * scale;
    }
    return e;
}

// Per point of every field: the bootstrap standard error over the replicas' means.
void profile_errors(const std::vector<WaveProfiles>& reps, WaveProfiles& prof) {
    auto fields = prof.fields();
    std::vector<std::vector<std::pair<std::string, const FieldStats*>>> rf;
    for (const auto& r : reps) rf.push_back(r.fields());
    for (std::size_t f = 0; f < fields.size(); ++f) {
        FieldStats& dst = *fields[f].second;
        dst.sem.assign(dst.mean.size(), nan_value);
        if (reps.size() < 2) continue;
        std::vector<double> v(reps.size());
        for (std::size_t m = 0; m < dst.mean.size(); ++m) {
            bool ok = true;
            for (std::size_t j = 0; j < reps.size() && ok; ++j) {
                const FieldStats* rs = f < rf[j].size() && rf[j][f].first == fields[f].first
                                           ? rf[j][f].second
                                           : nullptr;
                ok = rs && m < rs->mean.size();
                if (ok) v[j] = rs->mean[m];
            }
            if (ok) dst.sem[m] = stats::bootstrap_sem(v);
        }
    }
}

// kBootstrapResamples pooled results of the blocks, each a resample drawn by draw(count, rng)
// into the zeroed block counts, from the fixed seed (the same run gives the same errors);
// keep(profiles, summary) takes each.
template <class Draw, class Keep>
void resample_blocks(const WaveAnalyzer& ref, const FoldGrid& fold, const std::vector<Pool>& blocks,
                     const std::vector<PhaseSums>& phase_blocks, std::size_t realizations,
                     std::uint64_t seed, Draw draw, Keep keep) {
    std::mt19937_64 rng(seed);
    std::vector<int> count(blocks.size());
    for (int j = 0; j < kBootstrapResamples; ++j) {
        count.assign(blocks.size(), 0);
        draw(count, rng);
        WaveProfiles prof;
        WaveSummary sum;
        summarize(pooled(ref, fold, blocks, phase_blocks, count, realizations), ref.options().rdf,
                  prof, sum);
        keep(std::move(prof), std::move(sum));
    }
}

// Blocks: contiguous runs of L snapshots inside each used realization (remainder to the last).
void make_blocks(const std::vector<const WaveAnalyzer*>& realizations,
                 const std::vector<Segment>& segs, const std::vector<std::size_t>& used,
                 const std::vector<std::vector<PhasePoint>>& phases, const FoldGrid& fold,
                 std::size_t L, std::vector<Pool>& blocks, std::vector<PhaseSums>& phase_blocks) {
    const WaveAnalyzer& ref = *realizations.front();
    for (std::size_t i = 0; i < used.size(); ++i) {
        const Segment& seg = segs[used[i]];
        const std::size_t n = seg.last - seg.first;
        const std::size_t nb = std::max<std::size_t>(1, n / L);
        const std::size_t first_block = blocks.size();
        for (std::size_t b = 0; b < nb; ++b) {
            blocks.emplace_back(ref, fold);
            phase_blocks.push_back(PhaseSums{i, 0, 0, 0, 0, 0});
        }
        const auto& rec = realizations[used[i]]->average_records();
        const auto& ph = phases[i];
        for (std::size_t q = 0; q < n; ++q) {
            const std::size_t b = first_block + std::min(q / L, nb - 1);
            blocks[b].add_snapshot(rec[seg.first + q], ph[q].theta);
            phase_blocks[b].add(ph[q].t - ph.front().t,
                                ph[q].theta_unwrapped - ph.front().theta_unwrapped);
        }
    }
}

// Each used realization's own error, for the consistency check (WaveErrorInfo::
// realization_sem). Not the pooled bootstrap: resampling blocks across realizations counts
// their difference as noise, which hides the very difference the check looks for (a 0.48 run
// combined with a 0.44 one passed it that way). A stratified bootstrap instead: every
// realization resamples its own blocks only, so the error is the within-realization one, sem_w
// of the pooled numbers. The blocks are those of the pooled bootstrap (L snapshots) or shorter,
// so that the shortest realization has kMinStratumBlocks, with the short-block variance
// correction for L_w. Under the hypothesis tested (alike realizations) a realization of n_r of
// the N snapshots has sem_w sqrt(N / n_r). The speed's error is its own phase increments'.
constexpr std::size_t kMinStratumBlocks = 4;
void realization_errors(const std::vector<const WaveAnalyzer*>& realizations,
                        const std::vector<Segment>& segs, const std::vector<std::size_t>& used,
                        const std::vector<std::vector<PhasePoint>>& phases, const FoldGrid& fold,
                        std::size_t L, const stats::SeriesError& slowest,
                        const std::vector<double>& speed_sem, WaveErrorInfo& info) {
    const WaveAnalyzer& ref = *realizations.front();
    const std::size_t R = used.size();
    std::size_t n_min = std::numeric_limits<std::size_t>::max(), n_all = 0;
    for (const std::size_t u : used) {
        n_min = std::min(n_min, segs[u].last - segs[u].first);
        n_all += segs[u].last - segs[u].first;
    }
    const std::size_t Lw = std::max<std::size_t>(1, std::min(L, n_min / kMinStratumBlocks));
    WaveErrors within;
    if (n_min >= 2 * kMinStratumBlocks) {
        std::vector<Pool> blocks;
        std::vector<PhaseSums> phase_blocks;
        make_blocks(realizations, segs, used, phases, fold, Lw, blocks, phase_blocks);
        const std::size_t B = blocks.size();
        std::vector<std::vector<std::size_t>> own(R);
        for (std::size_t b = 0; b < B; ++b) own[phase_blocks[b].realization].push_back(b);
        std::vector<WaveSummary> reps;
        resample_blocks(
            ref, fold, blocks, phase_blocks, R, 0x7374726174756dULL + B,
            [&](std::vector<int>& count, std::mt19937_64& rng) {
                for (const auto& o : own) {
                    std::uniform_int_distribution<std::size_t> pick(0, o.size() - 1);
                    for (std::size_t q = 0; q < o.size(); ++q) ++count[o[pick(rng)]];
                }
            },
            [&](WaveProfiles&&, WaveSummary&& sum) { reps.push_back(std::move(sum)); });
        within = summary_errors(reps, stats::bootstrap_sem,
                                std::sqrt(stats::block_variance_correction(slowest, Lw)));
    }
    for (std::size_t i = 0; i < R; ++i) {
        const auto n = static_cast<double>(segs[used[i]].last - segs[used[i]].first);
        WaveErrors& e = info.realization_sem.emplace_back();
        for (const auto& w : kWaveNumbers)
            e.*w.sem = within.*w.sem * std::sqrt(static_cast<double>(n_all) / n);
        e.speed = i < speed_sem.size() ? speed_sem[i] : std::nan("");
    }
}

// The block bootstrap (WaveErrorInfo) and, with >= 2 realizations, their spread. Recomputes
// the pool block by block; the headline result `out` itself is not touched (its numbers stay
// those of the one-pass pool), only its errors, sems and replicas are filled in.
void add_errors(const std::vector<const WaveAnalyzer*>& realizations,
                const std::vector<Segment>& segs, const std::vector<std::size_t>& used,
                WaveResult& out, const FoldGrid& fold, const WaveErrorInfo* reference) {
    WaveErrorInfo& info = out.errors;
    if (used.empty()) return;
    const WaveAnalyzer& ref = *realizations.front();
    const int s_T = slot_in(ref.slots(), F::T), s_p = slot_in(ref.slots(), F::pressure);
    // Block length from the slowest headline series of any used realization, or from the
    // full window's correlation (reference) instead of this part's own estimate.
    HeadlineTau h;
    std::size_t n_total = 0;
    for (std::size_t i = 0; i < used.size(); ++i) {
        const Segment& seg = segs[used[i]];
        if (!reference)
            headline_tau(*realizations[used[i]], seg, out.phases[i], fold.k, s_T, s_p, h);
        n_total += seg.last - seg.first;
    }
    if (reference) {
        h.tau = reference->tau_int;
        h.series = reference->tau_series;
        h.converged = reference->converged;
        h.slowest = stats::SeriesError{};
        h.slowest.tau_int = reference->tau_int;
        h.slowest.rho = reference->rho;
    }
    info.tau_int = h.tau;
    info.tau_series = h.series;
    info.converged = h.converged;
    info.rho = h.slowest.rho;
    bool short_blocks = false;
    const std::size_t L = stats::block_length(
        h.tau, n_total, static_cast<std::size_t>(kMinResampleBlocks), short_blocks);
    info.block_snapshots = L;
    info.variance_correction = stats::block_variance_correction(h.slowest, L);
    info.block_time = static_cast<double>(L) * ref.options().snapshot_interval;
    std::vector<Pool> blocks;
    std::vector<PhaseSums> phase_blocks;
    make_blocks(realizations, segs, used, out.phases, fold, L, blocks, phase_blocks);
    const std::size_t B = blocks.size();
    info.short_blocks = short_blocks || B < static_cast<std::size_t>(kMinResampleBlocks);
    if (B < 2) return;
    info.blocks = static_cast<int>(B);
    // Block-bootstrap replicas: B blocks drawn with replacement, kBootstrapResamples times.
    std::uniform_int_distribution<std::size_t> pick(0, B - 1);
    resample_blocks(
        ref, fold, blocks, phase_blocks, used.size(), 0x62656477617665ULL + B,
        [&](std::vector<int>& count, std::mt19937_64& rng) {
            for (std::size_t i = 0; i < B; ++i) ++count[pick(rng)];
        },
        [&](WaveProfiles&& prof, WaveSummary&& sum) {
            for (auto& named : prof.fields()) named.second->std.clear();  // replicas: means only
            out.replicas.push_back(std::move(prof));
            out.replica_summaries.push_back(std::move(sum));
        });
    // Short blocks miss part of the correlation: every block error is scaled by the slowest
    // series' sqrt(tau_int/tau_L) (1 when the blocks are long).
    const double c = std::sqrt(info.variance_correction);
    info.sem = summary_errors(out.replica_summaries, stats::bootstrap_sem, c);
    profile_errors(out.replicas, out.profiles);
    for (auto& named : out.profiles.fields())
        for (double& v : named.second->sem) v *= c;
    // The speed's error from the phase increments. c = -(lambda/2 pi) <d theta>/dt: the mean
    // increment is a plain mean of a (weakly) correlated series, so the windowed tau_int of that
    // series gives its error directly (core/statistics.hpp). The block resampling of the
    // regression slope is not used for it: leaving a block out of a wandering phase leaves a
    // jump that the per-realization intercept cannot absorb, and over 8 independent runs that
    // (jackknife) error was 1.6x too small (tests/verification/dem_error_honesty.cpp). The value
    // stays the least-squares slope; for a phase that drifts like a random walk both estimate the
    // same mean velocity.
    std::vector<double> speed_sem;  // each realization's, when every one has its increments
    {
        double var = 0.0, n_all = 0.0;
        std::vector<std::pair<double, double>> per;  // (increments, sem of mean increment / dt)
        for (const auto& ph : out.phases) {
            if (ph.size() < 3) continue;
            std::vector<double> inc;
            for (std::size_t q = 1; q < ph.size(); ++q)
                inc.push_back((ph[q].theta_unwrapped - ph[q - 1].theta_unwrapped) /
                              (ph[q].t - ph[q - 1].t));
            const stats::SeriesError e = stats::series_error(inc);
            per.emplace_back(static_cast<double>(inc.size()), e.sem);
            n_all += static_cast<double>(inc.size());
            info.converged = info.converged && e.converged;
        }
        for (const auto& [n, sem] : per) var += (n / n_all) * (n / n_all) * sem * sem;
        if (!per.empty()) info.sem.speed = fold.lambda / two_pi * std::sqrt(var);
        if (per.size() == used.size())
            for (const auto& [n, sem] : per) speed_sem.push_back(fold.lambda / two_pi * sem);
    }
    // Between realizations: each realization's own summary, sd/sqrt(R), and its own error
    // (the full window only: a part's realizations are not tested).
    if (used.size() >= 2) {
        if (!reference)
            realization_errors(realizations, segs, used, out.phases, fold, L, h.slowest, speed_sem,
                               info);
        std::vector<WaveSummary> per;
        for (std::size_t i = 0; i < used.size(); ++i) {
            std::vector<int> only(B, 0);
            for (std::size_t b = 0; b < B; ++b) only[b] = phase_blocks[b].realization == i;
            WaveProfiles prof;
            WaveSummary sum;
            summarize(pooled(ref, fold, blocks, phase_blocks, only, used.size()), ref.options().rdf,
                      prof, sum);
            per.push_back(std::move(sum));
        }
        info.between = summary_errors(per, stats::sem_independent);
        info.realization_values = std::move(per);
    }
}

}  // namespace

WaveResult combine_wave_results(const std::vector<const WaveAnalyzer*>& realizations,
                                const CombineOptions& options) {
    WaveResult out;
    if (realizations.empty()) return out;
    const WaveAnalyzer& ref = *realizations.front();
    for (const auto* a : realizations)
        if (a->grid().points != ref.grid().points || a->mask() != ref.mask() ||
            a->max_mode() != ref.max_mode())
            throw RunError("combine_wave_results: realizations differ in grid or fields");

    std::vector<Segment> segs;
    for (const auto* a : realizations) segs.push_back(choose_segment(*a));
    const int k = majority_mode(segs);
    if (k == 0) return out;
    if (options.fraction < 1.0 || options.begin_fraction > 0.0) {  // a part of each segment
        for (auto& seg : segs) {
            const auto len = static_cast<double>(seg.last - seg.first);
            const auto b =
                static_cast<std::size_t>(std::floor(options.begin_fraction * len + 1e-9));
            const auto e = static_cast<std::size_t>(
                std::max(static_cast<double>(b) + 1.0, std::ceil(options.fraction * len - 1e-9)));
            seg.last = seg.first + std::min(e, seg.last - seg.first);
            seg.first += std::min(b, seg.last - seg.first - 1);
        }
    }

    Pool pool(ref, fold_grid(ref.grid(), k));
    const int s_phi = pool.slot_of(F::phi);
    WaveSummary& sum = out.summary;
    std::vector<std::size_t> used;  // the realizations averaged, in order
    std::vector<WaveSummary::RealizationModes> per;
    for (std::size_t r = 0; r < realizations.size(); ++r) {
        const Segment& seg = segs[r];
        WaveSummary::RealizationModes& rm = per.emplace_back();
        for (const ModeWindow& w : realizations[r]->average_windows()) {
            rm.window_t_begin.push_back(w.t_begin);
            rm.window_t_end.push_back(w.t_end);
            rm.window_modes.push_back(w.mode);
        }
        rm.mode = seg.mode;
        rm.snapshots = seg.empty() ? 0 : seg.last - seg.first;
        if (seg.empty()) continue;
        if (seg.mode != k) {
            ++sum.realizations_excluded;
            continue;
        }
        rm.used = true;
        ++sum.realizations_used;
        sum.mode_changed = sum.mode_changed || seg.mode_changed;
        sum.count_disagrees = sum.count_disagrees || seg.count_disagrees;
        auto phase = phase_series(*realizations[r], seg, s_phi, k);
        pool.add_phase(phase);
        const auto& rec = realizations[r]->average_records();
        for (std::size_t q = seg.first; q < seg.last; ++q)
            pool.add_snapshot(rec[q], phase[q - seg.first].theta);
        used.push_back(r);
        out.phases.push_back(std::move(phase));
    }
    summarize(pool, ref.options().rdf, out.profiles, sum);
    sum.per_realization = std::move(per);
    if (options.errors) add_errors(realizations, segs, used, out, pool.fold, options.reference);
    return out;
}

WaveTravel wave_travel(const WaveResult& w) {
    WaveTravel out;
    double span = 0.0;
    int n = 0;
    for (const auto& series : w.phases) {
        if (series.size() < 2) continue;
        span += series.back().t - series.front().t;
        ++n;
    }
    if (n == 0 || !(w.summary.wavelength > 0.0)) return out;
    out.duration = span / n;
    const double per_speed = out.duration / w.summary.wavelength;
    out.wavelengths = std::abs(w.summary.speed) * per_speed;
    out.wavelengths_sem = w.errors.sem.speed * per_speed;
    const double reach =
        out.wavelengths + (std::isfinite(out.wavelengths_sem) ? 2.0 * out.wavelengths_sem : 0.0);
    out.travelling = w.summary.present && !(reach < kMinTravelledWavelengths);
    return out;
}

bool averaging_target_met(const WaveResult& w, double target) {
    if (!w.summary.present || w.errors.blocks < kMinResampleBlocks || !w.errors.converged)
        return false;
    const bool standing = !wave_travel(w).travelling;
    for (const auto& h : kHeadlineNumbers) {
        if (standing && h.value == &WaveSummary::speed) continue;
        if (!(w.errors.sem.*h.sem <= target * std::abs(w.summary.*h.value))) return false;
    }
    return true;
}

}  // namespace bedwave::dem
