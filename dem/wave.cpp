// WaveAnalyzer: snapshot storage, the spin-up detector, mode windows and checkpoints
// (wave.hpp). The averaging itself is in wave_average.cpp.
#include "dem/wave.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>

#include "core/errors.hpp"
#include "dem/observers_bytes.hpp"

namespace bedwave::dem {

namespace {
constexpr std::uint32_t state_magic_v1 = 0x42575631;  // "BWV1": records only
constexpr std::uint32_t state_magic = 0x42575632;     // "BWV2": + pending samples, last phi
}  // namespace

std::vector<std::pair<std::string, const FieldStats*>> WaveProfiles::fields() const {
    std::vector<std::pair<std::string, const FieldStats*>> all;
    for (const auto& [name, f] : const_cast<WaveProfiles*>(this)->fields())
        all.emplace_back(name, f);
    return all;
}

std::vector<std::pair<std::string, FieldStats*>> WaveProfiles::fields() {
    std::vector<std::pair<std::string, FieldStats*>> all = {
        {"phi", &phi},           {"u_x", &u_x},
        {"u_y", &u_y},           {"u_z", &u_z},
        {"upec_x", &upec_x},     {"T", &T},
        {"T_xx", &T_xx},         {"T_yy", &T_yy},
        {"T_zz", &T_zz},         {"T_xy", &T_xy},
        {"T_xz", &T_xz},         {"T_yz", &T_yz},
        {"sigma_xx", &sigma_xx}, {"sigma_yy", &sigma_yy},
        {"sigma_zz", &sigma_zz}, {"sigma_xy", &sigma_xy},
        {"sigma_xz", &sigma_xz}, {"sigma_yz", &sigma_yz},
        {"pressure", &pressure}, {"g_contact", &g_contact},
        {"dudz", &dudz},         {"dudz_over_sqrtT", &dudz_over_sqrtT}};
    std::erase_if(all, [](const auto& p) { return p.second->empty(); });
    return all;
}

WaveAnalyzer::WaveAnalyzer(const CoarseGrid& grid, std::uint32_t mask, const WaveOptions& options)
    : grid_(grid), mask_(mask | field_bit(CoarseField::phi)), options_(options) {
    // Modes with lambda > dz: at lambda = dz the hat's transfer function sinc^2(pi dz/lambda)
    // is exactly zero, so such a mode carries nothing.
    nmax_ = options.max_mode > 0
                ? options.max_mode
                : std::max(1, static_cast<int>(std::ceil(grid.length / grid.dz - 1e-9)) - 1);
    for (int f = 0; f < coarse_field_count; ++f)
        if (mask_ & (std::uint32_t{1} << f)) slots_.push_back(f);
}

WaveAnalyzer::Record WaveAnalyzer::make_record(double t, const CoarseProfile& p,
                                               bool keep_fields) const {
    if (p.grid.points != grid_.points || (p.mask & mask_) != mask_)
        throw RunError("wave analyzer: snapshot profile does not match the analyzer's grid/fields");
    Record r;
    r.t = t;
    const auto phi = p.field(CoarseField::phi);
    for (const auto& c : mode_coefficients(phi, nmax_)) r.spectrum.push_back(std::abs(c));
    r.voids = count_voids(phi);
    if (keep_fields) {
        r.fields.reserve(slots_.size() * static_cast<std::size_t>(grid_.points));
        for (int f : slots_) {
            const auto v = p.field(static_cast<CoarseField>(f));
            r.fields.insert(r.fields.end(), v.begin(), v.end());
        }
    }
    return r;
}

void WaveAnalyzer::add_sample(double t, const CoarseProfile& p) {
    if (p.grid.points != grid_.points || (p.mask & mask_) != mask_)
        throw RunError("wave analyzer: sample profile does not match the analyzer's grid/fields");
    Sample s;
    s.t = t;
    s.fields.reserve(slots_.size() * static_cast<std::size_t>(grid_.points));
    for (int f : slots_) {
        const auto v = p.field(static_cast<CoarseField>(f));
        s.fields.insert(s.fields.end(), v.begin(), v.end());
    }
    pending_.push_back(std::move(s));
}

CoarseProfile WaveAnalyzer::with_samples(double t, const CoarseProfile& p) {
    constexpr double two_pi = 2.0 * std::numbers::pi;
    const auto M = static_cast<std::size_t>(grid_.points);
    const auto phi = p.field(CoarseField::phi);
    const auto c = mode_coefficients(phi, nmax_);
    int k = 1;
    for (int n = 2; n <= nmax_; ++n)
        if (std::abs(c[static_cast<std::size_t>(n - 1)]) >
            std::abs(c[static_cast<std::size_t>(k - 1)]))
            k = n;
    const auto s_phi = static_cast<std::size_t>(slot_in(slots_, CoarseField::phi));
    const bool have_ref = !last_phi_.empty();
    const double t_ref = have_ref ? last_t_ : pending_.front().t;
    const std::span<const double> ref_phi =
        have_ref ? std::span<const double>(last_phi_)
                 : std::span<const double>(pending_.front().fields.data() + s_phi * M, M);
    const double d = std::remainder(
        std::arg(c[static_cast<std::size_t>(k - 1)]) - std::arg(mode_coefficient(ref_phi, k)),
        two_pi);
    const double move = -d * (grid_.length / k) / two_pi;  // the wave's displacement t_ref -> t
    std::vector<double> sum(slots_.size() * M, 0.0);
    std::vector<int> count(sum.size(), 0);
    auto accumulate = [&](std::size_t i, double v) {
        if (!std::isfinite(v)) return;
        sum[i] += v;
        ++count[i];
    };
    for (std::size_t sl = 0; sl < slots_.size(); ++sl) {
        const auto v = p.field(static_cast<CoarseField>(slots_[sl]));
        for (std::size_t m = 0; m < M; ++m) accumulate(sl * M + m, v[m]);
    }
    for (const Sample& s : pending_) {
        const double shift = t > t_ref ? move * (t - s.t) / (t - t_ref) : 0.0;
        for (std::size_t sl = 0; sl < slots_.size(); ++sl) {
            const double* f = s.fields.data() + sl * M;
            for (std::size_t m = 0; m < M; ++m)
                accumulate(sl * M + m,
                           interp_periodic(f, grid_, grid_.z(static_cast<int>(m)) - shift));
        }
    }
    CoarseProfile out = p;
    for (std::size_t sl = 0; sl < slots_.size(); ++sl) {
        auto v = out.field(static_cast<CoarseField>(slots_[sl]));
        for (std::size_t m = 0; m < M; ++m) {
            const std::size_t i = sl * M + m;
            v[m] = count[i] > 0 ? sum[i] / count[i] : std::numeric_limits<double>::quiet_NaN();
        }
    }
    pending_.clear();
    return out;
}

void WaveAnalyzer::add(Phase phase, double t, const CoarseProfile& snapshot) {
    const bool sampled = !pending_.empty();
    CoarseProfile averaged;
    if (sampled) averaged = with_samples(t, snapshot);
    const CoarseProfile& p = sampled ? averaged : snapshot;
    if (phase == Phase::Spinup) {
        spin_.push_back(make_record(t, p, false));
        const auto P = static_cast<std::size_t>(options_.snapshots_per_window());
        if (spin_.size() % P == 0)
            spin_windows_.push_back(decide_mode(spin_, spin_.size() - P, spin_.size()));
    } else {
        avg_.push_back(make_record(t, p, true));
    }
    last_t_ = t;
    const auto phi = p.field(CoarseField::phi);
    last_phi_.assign(phi.begin(), phi.end());
}

void WaveAnalyzer::rebuild_spin_windows() {
    spin_windows_.clear();
    const auto P = static_cast<std::size_t>(options_.snapshots_per_window());
    for (std::size_t e = P; e <= spin_.size(); e += P)
        spin_windows_.push_back(decide_mode(spin_, e - P, e));
}

bool WaveAnalyzer::spinup_complete() const {
    const auto need = static_cast<std::size_t>(options_.stable_windows);
    if (spin_windows_.size() < need + 1) return false;
    for (std::size_t q = spin_windows_.size() - need; q < spin_windows_.size(); ++q) {
        const ModeWindow& a = spin_windows_[q - 1];
        const ModeWindow& b = spin_windows_[q];
        if (a.mode != b.mode || !(a.amplitude > 0.0)) return false;
        if (!(std::abs(b.amplitude - a.amplitude) < options_.tolerance * a.amplitude)) return false;
    }
    return true;
}

std::vector<ModeWindow> WaveAnalyzer::average_windows() const {
    std::vector<ModeWindow> w;
    const auto P = static_cast<std::size_t>(options_.snapshots_per_window());
    const std::size_t n = avg_.size();
    if (n == 0) return w;
    const std::size_t count = std::max<std::size_t>(1, n / P);
    // Equal windows of P snapshots; the remainder joins the last one.
    for (std::size_t q = 0; q < count; ++q)
        w.push_back(decide_mode(avg_, q * P, q + 1 == count ? n : (q + 1) * P));
    return w;
}

WaveResult WaveAnalyzer::result() const {
    return combine_wave_results({this});
}

std::vector<std::uint8_t> WaveAnalyzer::save_state() const {
    ByteWriter w;
    w.put(state_magic);
    w.put<std::int32_t>(grid_.points);
    w.put(mask_);
    w.put<std::int32_t>(nmax_);
    for (const auto* list : {&spin_, &avg_}) {
        w.put<std::uint64_t>(list->size());
        for (const Record& r : *list) {
            w.put(r.t);
            w.put<std::int32_t>(r.voids);
            w.put_vector(r.spectrum);
            w.put_vector(r.fields);
        }
    }
    w.put<std::uint64_t>(pending_.size());
    for (const Sample& s : pending_) {
        w.put(s.t);
        w.put_vector(s.fields);
    }
    w.put(last_t_);
    w.put_vector(last_phi_);
    return w.take();
}

void WaveAnalyzer::restore_state(const std::vector<std::uint8_t>& bytes) {
    ByteReader r(bytes, "wave analyzer");
    const auto magic = r.get<std::uint32_t>();
    if ((magic != state_magic && magic != state_magic_v1) ||
        r.get<std::int32_t>() != grid_.points || r.get<std::uint32_t>() != mask_ ||
        r.get<std::int32_t>() != nmax_)
        r.fail();
    std::vector<Record> lists[2];
    for (auto& list : lists) {
        const auto n = r.get<std::uint64_t>();
        for (std::uint64_t q = 0; q < n; ++q) {
            Record rec;
            rec.t = r.get<double>();
            rec.voids = r.get<std::int32_t>();
            rec.spectrum = r.get_vector<double>();
            rec.fields = r.get_vector<double>();
            list.push_back(std::move(rec));
        }
    }
    std::vector<Sample> pending;
    double last_t = 0.0;
    std::vector<double> last_phi;
    if (magic == state_magic) {
        const auto n = r.get<std::uint64_t>();
        for (std::uint64_t q = 0; q < n; ++q) {
            Sample s;
            s.t = r.get<double>();
            s.fields = r.get_vector<double>();
            pending.push_back(std::move(s));
        }
        last_t = r.get<double>();
        last_phi = r.get_vector<double>();
    }
    if (!r.done()) r.fail();
    pending_ = std::move(pending);
    last_t_ = last_t;
    last_phi_ = std::move(last_phi);
    spin_ = std::move(lists[0]);
    avg_ = std::move(lists[1]);
    rebuild_spin_windows();
}

}  // namespace bedwave::dem
