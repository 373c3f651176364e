// Coarse graining onto the fine hat grid (see coarse.hpp for the definitions).
#include "dem/coarse.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/errors.hpp"

namespace bedwave::dem {

namespace {

constexpr double particle_mass = std::numbers::pi / 6.0;  // dimensionless m (SPEC 1)

constexpr const char* field_names[coarse_field_count] = {
    "n",        "phi",      "u_x",      "u_y",      "u_z",      "upec_x",   "T_xx",
    "T_yy",     "T_zz",     "T_xy",     "T_xz",     "T_yz",     "T",        "sigma_xx",
    "sigma_yy", "sigma_zz", "sigma_xy", "sigma_xz", "sigma_yz", "pressure", "rdf_norm",
    "rdf_s1",   "rdf_s2",   "rdf_s3",   "rdf_s4",   "rdf_s5",   "g_contact"};

int wrap_index(int i, int n) {
    const int m = i % n;
    return m < 0 ? m + n : m;
}

// Antiderivative of the unit hat of half-width dz centred at 0: C(x) = Int_{-inf}^x h.
double hat_cumulative(double x, double dz) {
    if (x <= -dz) return 0.0;
    if (x >= dz) return dz;
    if (x < 0.0) return (x + dz) * (x + dz) / (2.0 * dz);
    return dz - (dz - x) * (dz - x) / (2.0 * dz);
}

// Calls fn(k_wrapped, weight) for every grid point within dz of the (unwrapped) position z.
template <class Fn>
void for_each_hat_point(const CoarseGrid& g, double z, Fn&& fn) {
    const int k_lo = static_cast<int>(std::ceil((z - g.dz) / g.spacing));
    const int k_hi = static_cast<int>(std::floor((z + g.dz) / g.spacing));
    for (int k = k_lo; k <= k_hi; ++k) {
        const double w = hat_weight(k * g.spacing, z, g.dz);
        if (w > 0.0) fn(wrap_index(k, g.points), w);
    }
}

// Same for the branch-line weight of the segment [za, zb] (unwrapped: periodic wrap is
// handled by wrapping the grid index, so a segment across z = 0 needs no special case).
template <class Fn>
void for_each_line_point(const CoarseGrid& g, double za, double zb, Fn&& fn) {
    const double a = std::min(za, zb), b = std::max(za, zb);
    const int k_lo = static_cast<int>(std::ceil((a - g.dz) / g.spacing));
    const int k_hi = static_cast<int>(std::floor((b + g.dz) / g.spacing));
    for (int k = k_lo; k <= k_hi; ++k) {
        const double w = hat_line_weight(k * g.spacing, a, b, g.dz);
        if (w > 0.0) fn(wrap_index(k, g.points), w);
    }
}

}  // namespace

const char* coarse_field_name(CoarseField f) {
    return field_names[static_cast<int>(f)];
}

double hat_weight(double z0, double z_i, double dz) {
    const double d = std::abs(z0 - z_i);
    return d < dz ? 1.0 - d / dz : 0.0;
}

double hat_line_weight(double z0, double z_a, double z_b, double dz) {
    const double a = std::min(z_a, z_b), b = std::max(z_a, z_b);
    // Below 1e-9 the difference quotient loses digits; the hat is linear there except at a
    // kink, so the midpoint value is accurate to O(length).
    if (b - a < 1e-9) return hat_weight(z0, 0.5 * (a + b), dz);
    return (hat_cumulative(b - z0, dz) - hat_cumulative(a - z0, dz)) / (b - a);
}

CoarseGrid make_coarse_grid(double dz, int subgrid, const BoxGeometry& box) {
    if (!(dz > 0.0)) throw InputError("coarse.dz", std::to_string(dz), "> 0");
    if (subgrid < 1) throw InputError("coarse.subgrid", std::to_string(subgrid), ">= 1");
    CoarseGrid g;
    g.length = box.L[2];
    g.area = box.area();
    g.subgrid = subgrid;
    g.points = std::max(subgrid, static_cast<int>(std::lround(g.length * subgrid / dz)));
    g.spacing = g.length / g.points;
    g.dz = subgrid * g.spacing;
    if (!(2.0 * g.dz < g.length))
        throw InputError("coarse.dz", std::to_string(dz),
                         "< L_z/2 = " + std::to_string(0.5 * g.length));
    return g;
}

CoarseProfile CoarseProfile::zeros(const CoarseGrid& g, std::uint32_t m) {
    CoarseProfile p;
    p.grid = g;
    p.mask = m;
    p.values.assign(static_cast<std::size_t>(coarse_field_count) * g.points, 0.0);
    return p;
}

CoarseSettings CoarseSettings::from_config(const CoarseConfig& c) {
    CoarseSettings s;
    s.velocity = s.temperature = s.stress = s.rdf = false;
    for (const auto& o : c.observables) {
        if (o == "phi") continue;  // always computed: the wave frame is built on it
        if (o == "velocity")
            s.velocity = true;
        else if (o == "temperature_tensor")
            s.temperature = true;
        else if (o == "stress")
            s.stress = true;
        else if (o == "rdf")
            s.rdf = true;
        else
            throw InputError("coarse.observables", o,
                             "phi, velocity, temperature_tensor, stress, rdf");
    }
    if (c.stress_weighting == "point")
        s.point_weighting = true;
    else if (c.stress_weighting != "line")
        throw InputError("coarse.stress_weighting", c.stress_weighting, "line, point");
    return s;
}

std::uint32_t CoarseSettings::mask(bool sheared) const {
    using F = CoarseField;
    std::uint32_t m = field_bit(F::n) | field_bit(F::phi);
    if (velocity) {
        m |= field_bit(F::u_x) | field_bit(F::u_y) | field_bit(F::u_z);
        if (sheared) m |= field_bit(F::upec_x);
    }
    if (temperature)
        for (F f : {F::T_xx, F::T_yy, F::T_zz, F::T_xy, F::T_xz, F::T_yz, F::T}) m |= field_bit(f);
    if (stress)
        for (F f : {F::sigma_xx, F::sigma_yy, F::sigma_zz, F::sigma_xy, F::sigma_xz, F::sigma_yz,
                    F::pressure})
            m |= field_bit(f);
    if (rdf)
        for (F f :
             {F::rdf_norm, F::rdf_s1, F::rdf_s2, F::rdf_s3, F::rdf_s4, F::rdf_s5, F::g_contact})
            m |= field_bit(f);
    return m;
}

CoarseGrainer::CoarseGrainer(const CoarseSettings& settings, double dz, int subgrid,
                             const BoxGeometry& box)
    : settings_(settings),
      grid_(make_coarse_grid(dz, subgrid, box)),
      mask_(settings.mask(box.shear_rate != 0.0)) {}

CoarseGrainer::CoarseGrainer(const CoarseConfig& config, const BoxGeometry& box)
    : CoarseGrainer(CoarseSettings::from_config(config), config.dz, config.subgrid, box) {}

CoarseProfile CoarseGrainer::compute(const ParticleState& s, const BoxGeometry& box,
                                     const std::vector<PairForce>* pairs) const {
    using F = CoarseField;
    const CoarseGrid& g = grid_;
    if (std::abs(box.L[2] - g.length) > 1e-12 * g.length ||
        std::abs(box.area() - g.area) > 1e-12 * g.area)
        throw RunError("coarse graining: box differs from the one the grid was made for");
    if (settings_.stress && pairs == nullptr)
        throw RunError("coarse graining: stress requested but no pair forces were collected");

    CoarseProfile p = CoarseProfile::zeros(g, mask_);
    const std::size_t N = s.size();
    const double norm = 1.0 / (g.area * g.dz);  // 1/(A dz)
    const bool need_u = settings_.velocity || settings_.temperature || settings_.stress;
    const bool need_T = settings_.temperature || settings_.stress;
    const double gdot = box.shear_rate;
    const double y_mid = 0.5 * box.L[1];
    auto vpec_x = [&](std::size_t i) { return s.vx[i] - gdot * (s.y[i] - y_mid); };

    // Pass 1: Sum h (in n) and Sum h v.
    auto n = p.field(F::n);
    std::vector<double> hx(g.points, 0.0), hy(g.points, 0.0), hz(g.points, 0.0), hpx(g.points, 0.0);
    for (std::size_t i = 0; i < N; ++i) {
        for_each_hat_point(g, s.z[i], [&](int k, double w) {
            n[k] += w;
            if (need_u) {
                hx[k] += w * s.vx[i];
                hy[k] += w * s.vy[i];
                hz[k] += w * s.vz[i];
                hpx[k] += w * vpec_x(i);
            }
        });
    }
    // Mean velocities: NaN where no particle touches the point (undefined, skipped later).
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::vector<double> ux(g.points, nan), uy(g.points, nan), uz(g.points, nan), upx(g.points, nan);
    for (int k = 0; k < g.points; ++k) {
        if (n[k] > 0.0) {
            ux[k] = hx[k] / n[k];
            uy[k] = hy[k] / n[k];
            uz[k] = hz[k] / n[k];
            upx[k] = hpx[k] / n[k];
        }
    }
    const std::vector<double> hsum(n.begin(), n.end());  // Sum h (N_c of the RDF)

    // Pass 2: the temperature tensor from the peculiar fluctuations v~ = v_pec - u_pec.
    std::array<std::vector<double>, 6> tt;  // xx yy zz xy xz yz, as Sum h v~a v~b
    if (need_T) {
        for (auto& t : tt) t.assign(g.points, 0.0);
        for (std::size_t i = 0; i < N; ++i) {
            const double vpx = vpec_x(i);
            for_each_hat_point(g, s.z[i], [&](int k, double w) {
                const double a = vpx - upx[k], b = s.vy[i] - uy[k], c = s.vz[i] - uz[k];
                tt[0][k] += w * a * a;
                tt[1][k] += w * b * b;
                tt[2][k] += w * c * c;
                tt[3][k] += w * a * b;
                tt[4][k] += w * a * c;
                tt[5][k] += w * b * c;
            });
        }
    }

    // Contact part of the stress, Sum_c w_c l_a f_b (symmetrised off the diagonal).
    std::array<std::vector<double>, 6> sc;
    if (settings_.stress) {
        for (auto& t : sc) t.assign(g.points, 0.0);
        for (const PairForce& c : *pairs) {
            const auto& l = c.l;
            const auto& f = c.f;
            const double v[6] = {l[0] * f[0],
                                 l[1] * f[1],
                                 l[2] * f[2],
                                 0.5 * (l[0] * f[1] + l[1] * f[0]),
                                 0.5 * (l[0] * f[2] + l[2] * f[0]),
                                 0.5 * (l[1] * f[2] + l[2] * f[1])};
            const double zj = s.z[c.j];
            auto add = [&](int k, double w) {
                for (int a = 0; a < 6; ++a) sc[static_cast<std::size_t>(a)][k] += w * v[a];
            };
            if (settings_.point_weighting)
                for_each_hat_point(g, zj + 0.5 * l[2], add);
            else
                for_each_line_point(g, zj, zj + l[2], add);
        }
    }

    // RDF shell counts, hat-weighted per particle.
    std::vector<std::uint32_t> shell_counts;
    if (settings_.rdf) shell_counts = rdf_shell_counts(s, box, settings_.rdf_params);

    // Assemble the fields.
    for (int k = 0; k < g.points; ++k) n[k] *= norm;
    auto phi = p.field(F::phi);
    for (int k = 0; k < g.points; ++k) phi[k] = n[k] * particle_mass;
    if (settings_.velocity) {
        std::copy(ux.begin(), ux.end(), p.field(F::u_x).begin());
        std::copy(uy.begin(), uy.end(), p.field(F::u_y).begin());
        std::copy(uz.begin(), uz.end(), p.field(F::u_z).begin());
        if (p.has(F::upec_x)) std::copy(upx.begin(), upx.end(), p.field(F::upec_x).begin());
    }
    std::array<std::vector<double>, 6> T;  // T_ab
    if (need_T) {
        for (std::size_t a = 0; a < 6; ++a) {
            T[a].assign(g.points, nan);
            for (int k = 0; k < g.points; ++k)
                if (hsum[static_cast<std::size_t>(k)] > 0.0)
                    T[a][k] = tt[a][k] / hsum[static_cast<std::size_t>(k)];
        }
    }
    if (settings_.temperature) {
        const F tf[6] = {F::T_xx, F::T_yy, F::T_zz, F::T_xy, F::T_xz, F::T_yz};
        for (std::size_t a = 0; a < 6; ++a)
            std::copy(T[a].begin(), T[a].end(), p.field(tf[a]).begin());
        auto Ts = p.field(F::T);
        for (int k = 0; k < g.points; ++k) Ts[k] = (T[0][k] + T[1][k] + T[2][k]) / 3.0;
    }
    if (settings_.stress) {
        const F sf[6] = {F::sigma_xx, F::sigma_yy, F::sigma_zz,
                         F::sigma_xy, F::sigma_xz, F::sigma_yz};
        for (std::size_t a = 0; a < 6; ++a) {
            auto out = p.field(sf[a]);
            for (int k = 0; k < g.points; ++k) {
                // Kinetic part (1/(A dz)) Sum h m v~ v~ = m n T_ab; zero where no particles.
                const double kin =
                    hsum[static_cast<std::size_t>(k)] > 0.0 ? particle_mass * n[k] * T[a][k] : 0.0;
                out[k] = kin + norm * sc[a][k];
            }
        }
        auto pr = p.field(F::pressure);
        auto sxx = p.field(F::sigma_xx), syy = p.field(F::sigma_yy), szz = p.field(F::sigma_zz);
        for (int k = 0; k < g.points; ++k) pr[k] = (sxx[k] + syy[k] + szz[k]) / 3.0;
    }
    if (settings_.rdf) {
        const RdfParams& rp = settings_.rdf_params;
        const auto S = static_cast<std::size_t>(rp.shells);
        const F shell_field[rdf_max_shells] = {F::rdf_s1, F::rdf_s2, F::rdf_s3, F::rdf_s4,
                                               F::rdf_s5};
        for (std::size_t i = 0; i < N; ++i) {
            for_each_hat_point(g, s.z[i], [&](int k, double w) {
                for (std::size_t sh = 0; sh < S; ++sh)
                    p.field(shell_field[sh])[k] += w * shell_counts[i * S + sh];
            });
        }
        auto rn = p.field(F::rdf_norm);
        auto gc = p.field(F::g_contact);
        for (int k = 0; k < g.points; ++k) {
            rn[k] = hsum[static_cast<std::size_t>(k)] * n[k];  // N_c n
            std::array<double, rdf_max_shells> gn{};
            gn.fill(nan);
            if (rn[k] > 0.0)
                for (std::size_t sh = 0; sh < S; ++sh)
                    gn[sh] = p.field(shell_field[sh])[k] /
                             (rn[k] * rp.shell_volume(static_cast<int>(sh) + 1));
            gc[k] = rdf_extrapolate_to_contact(gn, rp);
        }
    }
    return p;
}

}  // namespace bedwave::dem
