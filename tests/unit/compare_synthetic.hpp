// Synthetic travelling-wave profiles with known transport coefficients, for the compare tests.
//
// phi(z) = 0.45 + 0.1 sin(k z), u_z = A sin(k z): du_z/dz changes sign at k z = pi/2, 3 pi/2,
// so each branch spans the whole phi range [0.35, 0.55] (needed to compare at equal phi).
// The stresses are built from the *discrete* derivative the library computes (periodic central
// differences: A sin(k dz)/dz cos(k z)), so estimators can be checked to round-off:
//   Tr(sigma)/3 = p_s(phi) [x T ratio on compaction] - mu_b du_z/dz   (mu_b = 0 on dilation:
//                 the assumption behind the paper's eq. [compute])
//   sigma_zz = Tr/3 - (4/3) mu_s du_z/dz, sigma_xx = sigma_yy = Tr/3 + (2/3) mu_s du_z/dz.
// p_s and T are linear in phi so that linear interpolation at equal phi is exact.
#pragma once

#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "compare/profiles.hpp"
#include "core/h5.hpp"

namespace bedwave::compare::test {

struct Synthetic {
    int n = 400;
    double L = 10.0, A = 0.05;
    double T_ratio_comp = 1.0;  // T_comp / T_dil at equal phi
    static double p_s(double phi) { return 0.1 + 2.0 * phi; }
    static double T_of(double phi) { return 0.01 + 0.02 * phi; }
    static double mu_s(double phi, double T) { return 0.5 * phi * std::sqrt(T); }
    static double mu_b(double phi, double T) { return 0.3 * phi * phi * std::sqrt(T); }
    double k() const { return 2.0 * std::numbers::pi / L; }
    double dz() const { return L / n; }
    double dudz(double z) const { return A * std::sin(k() * dz()) / dz() * std::cos(k() * z); }

    DemProfiles build() const {
        std::vector<double> z, phi, u, T, sxx, syy, szz, g;
        for (int i = 0; i < n; ++i) {
            const double zi = i * dz();
            const double ph = 0.45 + 0.1 * std::sin(k() * zi);
            const double d = dudz(zi);
            const bool comp = d < 0.0;
            const double Ti = T_of(ph) * (comp ? T_ratio_comp : 1.0);
            const double tr3 =
                p_s(ph) * (comp ? T_ratio_comp : 1.0) - (comp ? mu_b(ph, Ti) * d : 0.0);
            const double ms = mu_s(ph, Ti);
            z.push_back(zi);
            phi.push_back(ph);
            u.push_back(A * std::sin(k() * zi));
            T.push_back(Ti);
            szz.push_back(tr3 - 4.0 / 3.0 * ms * d);
            sxx.push_back(tr3 + 2.0 / 3.0 * ms * d);
            syy.push_back(tr3 + 2.0 / 3.0 * ms * d);
            g.push_back(1.0 / (1.0 - ph / 0.6));
        }
        return DemProfiles::from_fields(z, phi, u, T, sxx, syy, szz, g);
    }
};

// The fields of /dem/profiles a run directory holds, with their names there.
inline std::vector<std::pair<const char*, const ProfileField*>> profile_fields(
    const DemProfiles& s) {
    return {{"phi", &s.phi},
            {"u_z", &s.u_z},
            {"T", &s.T},
            {"sigma_xx", &s.sigma_xx},
            {"sigma_yy", &s.sigma_yy},
            {"sigma_zz", &s.sigma_zz},
            {"pressure", &s.pressure},
            {"g_contact", &s.g_contact},
            {"dudz", &s.dudz},
            {"dudz_over_sqrtT", &s.dudz_over_sqrtT}};
}

// The branch labels of a profile: -1 compaction, +1 dilation, 0 where |du_z/dz|/sqrt(T) <= 0.02.
inline std::vector<int> branch_labels(const DemProfiles& s) {
    std::vector<int> br;
    for (double r : s.dudz_over_sqrtT.mean) br.push_back(r < -0.02 ? -1 : (r > 0.02 ? 1 : 0));
    return br;
}

// /dem/profiles of a run directory from s: z, every field's mean and the branch labels.
inline void write_profile_means(H5Out& out, const DemProfiles& s) {
    const std::string b = "/dem/profiles/";
    out.write(b + "z", s.z);
    for (const auto& [name, fld] : profile_fields(s)) out.write(b + name, fld->mean);
    out.write(b + "branch", branch_labels(s));
}

}  // namespace bedwave::compare::test
