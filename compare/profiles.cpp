#include "compare/profiles.hpp"

#include <cmath>
#include <cstddef>
#include <utility>

#include "core/errors.hpp"
#include "core/h5.hpp"

namespace bedwave::compare {

namespace {

// du/dz by periodic central differences on a uniform grid (the DEM observer's rule, SPEC 2.6).
std::vector<double> periodic_derivative(const std::vector<double>& z,
                                        const std::vector<double>& u) {
    const std::size_t n = z.size();
    std::vector<double> d(n, 0.0);
    if (n < 3) return d;
    const double dz = z[1] - z[0];
    for (std::size_t i = 0; i < n; ++i) {
        const double up = u[(i + 1) % n], um = u[(i + n - 1) % n];
        d[i] = (up - um) / (2.0 * dz);
    }
    return d;
}

void fill_rate(DemProfiles& p) {
    p.dudz_over_sqrtT.mean.resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        p.dudz_over_sqrtT.mean[i] = p.dudz.mean[i] / std::sqrt(p.T.mean[i]);
    }
}

void fill_pressure(DemProfiles& p) {
    const std::size_t n = p.size();
    p.pressure.mean.resize(n);
    p.pressure.std.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        p.pressure.mean[i] = (p.sigma_xx.mean[i] + p.sigma_yy.mean[i] + p.sigma_zz.mean[i]) / 3.0;
        // Independent components (first order; the components are in fact correlated).
        const double a = p.sigma_xx.std_at(i), b = p.sigma_yy.std_at(i), c = p.sigma_zz.std_at(i);
        p.pressure.std[i] = std::sqrt(a * a + b * b + c * c) / 3.0;
    }
}

}  // namespace

DemProfiles DemProfiles::from_fields(std::vector<double> z, std::vector<double> phi,
                                     std::vector<double> u_z, std::vector<double> T,
                                     std::vector<double> sigma_xx, std::vector<double> sigma_yy,
                                     std::vector<double> sigma_zz, std::vector<double> g_contact) {
    DemProfiles p;
    p.z = std::move(z);
    p.phi.mean = std::move(phi);
    p.u_z.mean = std::move(u_z);
    p.T.mean = std::move(T);
    p.sigma_xx.mean = std::move(sigma_xx);
    p.sigma_yy.mean = std::move(sigma_yy);
    p.sigma_zz.mean = std::move(sigma_zz);
    p.g_contact.mean = std::move(g_contact);
    p.validate_lengths_for_synthetic();
    fill_pressure(p);
    p.dudz.mean = periodic_derivative(p.z, p.u_z.mean);
    fill_rate(p);
    return p;
}

void DemProfiles::validate_lengths_for_synthetic() const {
    const std::size_t n = size();
    for (const auto* f : {&phi, &u_z, &T, &sigma_xx, &sigma_yy, &sigma_zz}) {
        if (f->mean.size() != n) {
            throw InputError("DemProfiles::from_fields: every field needs " + std::to_string(n) +
                             " points (one per z)");
        }
    }
}

void DemProfiles::validate() const {
    const std::size_t n = size();
    auto need = [&](const ProfileField& f, const char* name) {
        if (f.mean.size() != n) {
            throw InputError(std::string("DEM profiles: field '") + name + "' has " +
                             std::to_string(f.mean.size()) + " points, z has " + std::to_string(n));
        }
        if (!f.std.empty() && f.std.size() != n) {
            throw InputError(std::string("DEM profiles: '") + name + "_std' has the wrong length");
        }
    };
    if (n < 3) throw InputError("DEM profiles: fewer than 3 points in z");
    need(phi, "phi");
    need(T, "T");
    need(pressure, "pressure");
    need(dudz, "dudz");
    need(dudz_over_sqrtT, "dudz_over_sqrtT");
    for (const auto& [f, name] :
         {std::pair{&sigma_xx, "sigma_xx"}, std::pair{&sigma_zz, "sigma_zz"},
          std::pair{&sigma_xy, "sigma_xy"}, std::pair{&g_contact, "g_contact"}}) {
        if (!f->mean.empty()) need(*f, name);
    }
    if (!branch.empty() && branch.size() != n) {
        throw InputError("DEM profiles: 'branch' has the wrong length");
    }
}

namespace {

// The fields of /dem/profiles (and of the replica rows in /dem/bootstrap) as compare/ reads them.
const std::pair<const char*, ProfileField DemProfiles::*> kFields[] = {
    {"phi", &DemProfiles::phi},
    {"u_z", &DemProfiles::u_z},
    {"T", &DemProfiles::T},
    {"T_xx", &DemProfiles::T_xx},
    {"T_yy", &DemProfiles::T_yy},
    {"T_zz", &DemProfiles::T_zz},
    {"sigma_xx", &DemProfiles::sigma_xx},
    {"sigma_yy", &DemProfiles::sigma_yy},
    {"sigma_zz", &DemProfiles::sigma_zz},
    {"sigma_xy", &DemProfiles::sigma_xy},
    {"pressure", &DemProfiles::pressure},
    {"g_contact", &DemProfiles::g_contact},
    {"dudz", &DemProfiles::dudz},
    {"dudz_over_sqrtT", &DemProfiles::dudz_over_sqrtT}};

// Rebuilds what an older file does not store (pressure from the sigmas, du_z/dz from u_z, the
// rate), then validates, naming the file (and replica) on failure.
void complete(DemProfiles& p, const std::string& what) {
    const std::size_t n = p.size();
    if (p.pressure.mean.empty() && p.sigma_xx.mean.size() == n && p.sigma_yy.mean.size() == n &&
        p.sigma_zz.mean.size() == n) {
        fill_pressure(p);
    }
    if (p.dudz.mean.empty() && p.u_z.mean.size() == n)
        p.dudz.mean = periodic_derivative(p.z, p.u_z.mean);
    if (p.dudz_over_sqrtT.mean.empty() && p.dudz.mean.size() == n && p.T.mean.size() == n) {
        fill_rate(p);
    }
    try {
        p.validate();
    } catch (const InputError& e) {
        throw InputError(what + ": " + e.what());
    }
}

}  // namespace

DemProfiles read_dem_profiles(const std::string& results_h5) {
    const H5In in(results_h5);
    const std::string base = "/dem/profiles/";
    if (!in.is_dataset(base + "z")) {
        throw InputError("compare input", results_h5,
                         "a results.h5 with /dem/profiles (run the dem stage first)");
    }
    DemProfiles p;
    p.z = in.read(base + "z");
    for (const auto& [name, member] : kFields) {
        ProfileField& f = p.*member;
        if (in.is_dataset(base + name)) f.mean = in.read(base + name);
        if (in.is_dataset(base + name + "_std")) f.std = in.read(base + name + "_std");
    }
    if (in.is_dataset(base + "branch")) {
        for (auto b : in.read_ints(base + "branch")) p.branch.push_back(static_cast<int>(b));
    }
    complete(p, results_h5);
    return p;
}

std::vector<DemProfiles> read_dem_replicas(const std::string& results_h5) {
    const DemProfiles full = read_dem_profiles(results_h5);
    const H5In in(results_h5);
    const std::string base = "/dem/bootstrap/";
    if (!in.is_group("/dem/bootstrap")) return {};
    const std::size_t n = full.size();
    std::size_t B = 0;
    for (const auto& [name, member] : kFields) {
        if (!in.is_dataset(base + name)) continue;
        const auto shape = in.shape(base + name);
        if (shape.size() != 2 || shape[1] != n || (B != 0 && shape[0] != B)) {
            throw InputError(results_h5 + ": " + base + name + " is not (replicas x " +
                             std::to_string(n) + " points) like the other replicas");
        }
        B = shape[0];
    }
    if (B == 0) return {};
    // Each replica repeats the full analysis with its own means and branch labels; the
    // spreads (*_std, the weights of the fits) stay those of the full profile, so that a
    // replica differs from the full analysis only by the block it leaves out.
    std::vector<DemProfiles> reps(B, DemProfiles{});
    for (auto& r : reps) r.z = full.z;
    for (const auto& [name, member] : kFields) {
        if (!in.is_dataset(base + name)) continue;
        const H5Matrix m = in.read_2d(base + name);
        for (std::size_t j = 0; j < B; ++j) {
            ProfileField& f = reps[j].*member;
            f.mean.assign(m.data.begin() + static_cast<std::ptrdiff_t>(j * n),
                          m.data.begin() + static_cast<std::ptrdiff_t>((j + 1) * n));
            f.std = (full.*member).std;
        }
    }
    if (in.is_dataset(base + "branch")) {
        const H5Matrix m = in.read_2d(base + "branch");
        if (m.rows == B && m.cols == n)
            for (std::size_t j = 0; j < B; ++j)
                for (std::size_t i = 0; i < n; ++i)
                    reps[j].branch.push_back(static_cast<int>(std::lround(m(j, i))));
    }
    for (std::size_t j = 0; j < B; ++j)
        complete(reps[j], results_h5 + " (bootstrap resample " + std::to_string(j) + ")");
    return reps;
}

double read_replica_variance_correction(const std::string& results_h5) {
    const H5In in(results_h5);
    if (in.is_group("/dem/bootstrap") && in.has_attribute("/dem/bootstrap", "variance_correction"))
        return in.read_attribute_double("/dem/bootstrap", "variance_correction");
    return std::nan("");
}

std::string read_scene_text(const std::string& results_h5) {
    const H5In in(results_h5);
    if (!in.has_attribute("/", "scene")) return {};
    return in.read_attribute_string("/", "scene");
}

}  // namespace bedwave::compare
