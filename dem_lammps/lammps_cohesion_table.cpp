#include "dem_lammps/lammps_cohesion_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "core/errors.hpp"
#include "core/format.hpp"
#include "dem/contact/cohesion_hamaker.hpp"

namespace bedwave::dem {

namespace {

// r_lo, r_hi exactly as LAMMPS will read them back from the file.
double reread(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::strtod(buf, nullptr);
}

}  // namespace

CohesionTable CohesionTable::design(const ContactParams& cp) {
    CohesionTable t;
    t.force_at_contact = cp.cohesion_force;
    t.delta = cp.delta;
    const double kink2 = (1.0 + cp.delta) * (1.0 + cp.delta);
    const double cut2 = cp.cutoff() * cp.cutoff();
    const double lo2 = (1.0 - kMaxOverlap) * (1.0 - kMaxOverlap);
    const double h_target = kSpacingOverDelta * cp.delta;
    const double above = std::ceil((cut2 - kink2) / h_target);
    const double h = (cut2 - kink2) / above;
    const double below = std::ceil((kink2 - lo2) / h);
    if (!(above + below + 1.0 <= static_cast<double>(kMaxPoints))) {
        throw InputError("particles.min_separation", shortest(cp.delta),
                         ">= " + shortest(cp.delta * (above + below + 1.0) / kMaxPoints) +
                             " with dem.backend = \"lammps\" (the cohesion table would need " +
                             shortest(above + below + 1.0) + " points, more than " +
                             std::to_string(kMaxPoints) + ")");
    }
    t.kink = static_cast<long long>(below);
    t.points = static_cast<long long>(above + below) + 1;
    t.r_lo = reread(std::sqrt(kink2 - below * h));
    t.r_hi = reread(cp.cutoff());
    return t;
}

double CohesionTable::rsq(long long i) const {
    // pair_table.cpp, read_table with RSQ: rlo^2 + (rhi^2 - rlo^2) i / (N - 1).
    return r_lo * r_lo +
           (r_hi * r_hi - r_lo * r_lo) * static_cast<double>(i) / static_cast<double>(points - 1);
}

double CohesionTable::native_force(double r) const {
    ContactParams p;
    p.cohesion_force = force_at_contact;
    p.delta = delta;
    double fn = 0.0;
    HamakerCohesion(p).add(r, fn);
    return fn;
}

double CohesionTable::interpolated_force(double r) const {
    // pair_table.cpp, compute_table (LINEAR, match) and compute: the stored value at point i is
    // F_i / r_i at r_i^2 = inner^2 + i delta, interpolated linearly in r^2; force = value * r.
    const double inner2 = r_lo * r_lo;
    const double d = (r_hi * r_hi - inner2) / static_cast<double>(points - 1);
    const double rr = r * r;
    const auto i = std::min(static_cast<long long>((rr - inner2) / d), points - 2);
    auto stored = [&](long long k) {
        const double rk2 = inner2 + static_cast<double>(k) * d;
        return native_force(std::sqrt(rsq(k))) / std::sqrt(rk2);
    };
    const double fi = stored(i), fj = stored(i + 1);
    const double frac = (rr - (inner2 + static_cast<double>(i) * d)) / d;
    return (fi + frac * (fj - fi)) * r;
}

double CohesionTable::max_relative_error(int per_interval) const {
    double worst = 0.0;
    for (long long i = 0; i + 1 < points; ++i) {
        const double a = rsq(i), b = rsq(i + 1);
        for (int k = 1; k <= per_interval; ++k) {
            const double r = std::sqrt(a + (b - a) * static_cast<double>(k) / (per_interval + 1.0));
            const double n = native_force(r);
            worst = std::max(worst, std::fabs(interpolated_force(r) - n) / std::fabs(n));
        }
    }
    return worst;
}

std::string CohesionTable::range_text() const {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.17g %.17g", r_lo, r_hi);
    return buf;
}

bool CohesionTable::write(const std::string& path, const std::string& keyword) const {
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "w"), std::fclose);
    if (!f) return false;
    std::FILE* fp = f.get();
    const double s_cut = r_hi - 1.0;
    std::fprintf(fp,
                 "# bedwave: Hamaker cohesion with a minimum separation (SPEC 2.2), "
                 "F = -Bo (pi/6) min(1, (delta/s)^2), s = r - 1\n"
                 "# Bo pi/6 = %.17g, delta = %.17g, cut-off r = %.17g; %lld points uniform in "
                 "r^2, point %lld at r = 1 + delta\n\n%s\nN %lld RSQ %s\n\n",
                 force_at_contact, delta, r_hi, points, kink, keyword.c_str(), points,
                 range_text().c_str());
    const double e_kink = -force_at_contact * delta * delta * (1.0 / delta - 1.0 / s_cut);
    for (long long i = 0; i < points; ++i) {
        const double r = std::sqrt(rsq(i));
        const double s = r - 1.0;
        const double e = s > delta ? -force_at_contact * delta * delta * (1.0 / s - 1.0 / s_cut)
                                   : e_kink - force_at_contact * (delta - s);
        std::fprintf(fp, "%lld %.17g %.17g %.17g\n", i + 1, r, e, native_force(r));
    }
    return std::ferror(fp) == 0;
}

}  // namespace bedwave::dem
