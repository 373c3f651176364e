#include "compare/branches.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

namespace bedwave::compare {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double hypot3(double a, double b, double c) {
    return std::sqrt(a * a + b * b + c * c);
}

Branch build_branch(const DemProfiles& p, const std::vector<int>& labels, BranchKind kind) {
    std::vector<std::size_t> index;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (labels[i] == static_cast<int>(kind)) index.push_back(i);
    }
    std::stable_sort(index.begin(), index.end(),
                     [&](std::size_t a, std::size_t c) { return p.phi.mean[a] < p.phi.mean[c]; });
    return branch_of_points(p, std::move(index), kind);
}

}  // namespace

Branch branch_of_points(const DemProfiles& p, std::vector<std::size_t> index, BranchKind kind) {
    Branch b;
    b.kind = kind;
    b.index = std::move(index);
    const bool has_g = p.g_contact.mean.size() == p.size();
    const bool has_sxx = p.sigma_xx.mean.size() == p.size();
    const bool has_szz = p.sigma_zz.mean.size() == p.size();
    const bool has_syy = p.sigma_yy.mean.size() == p.size();
    for (std::size_t i : b.index) {
        const double phi = p.phi.mean[i], T = p.T.mean[i], pr = p.pressure.mean[i];
        const double sphi = p.phi.std_at(i), sT = p.T.std_at(i), spr = p.pressure.std_at(i);
        b.phi.push_back(phi);
        b.phi_std.push_back(sphi);
        b.T.push_back(T);
        b.T_std.push_back(sT);
        b.pressure.push_back(pr);
        b.pressure_std.push_back(spr);
        // Tr(sigma)/(3 phi T): relative errors added in quadrature (independent, first order).
        const double red = pr / (phi * T);
        b.reduced_pressure.push_back(red);
        b.reduced_pressure_std.push_back(std::fabs(red) * hypot3(spr / pr, sphi / phi, sT / T));
        const double szz = has_szz ? p.sigma_zz.mean[i] : kNaN;
        const double sszz = has_szz ? p.sigma_zz.std_at(i) : 0.0;
        const double sxx = has_sxx ? p.sigma_xx.mean[i] : kNaN;
        const double ssxx = has_sxx ? p.sigma_xx.std_at(i) : 0.0;
        b.sigma_zz_minus_p.push_back(szz - pr);
        b.sigma_zz_minus_p_std.push_back(std::hypot(sszz, spr));
        b.normal_difference.push_back(szz - sxx);
        b.normal_difference_std.push_back(std::hypot(sszz, ssxx));
        const double syy = has_syy ? p.sigma_yy.mean[i] : kNaN;
        b.sigma_zz_over_xx.push_back(sxx != 0.0 ? szz / sxx : kNaN);
        b.sigma_yy_over_xx.push_back(sxx != 0.0 ? syy / sxx : kNaN);
        b.g_contact.push_back(has_g ? p.g_contact.mean[i] : kNaN);
        b.g_contact_std.push_back(has_g ? p.g_contact.std_at(i) : 0.0);
        const double d = p.dudz.mean[i];
        b.dudz.push_back(d);
        b.dudz_std.push_back(p.dudz.std_at(i));
        b.rate.push_back(p.dudz_over_sqrtT.mean[i]);
        b.rate_std.push_back(p.dudz_over_sqrtT.std_at(i));
    }
    return b;
}

std::string branch_name(BranchKind k) {
    return k == BranchKind::Compaction ? "compaction" : "dilation";
}

int branch_label(double dudz, double T, double threshold) {
    if (!std::isfinite(dudz) || !(T > 0.0)) return 0;
    if (std::fabs(dudz) < threshold * std::sqrt(T)) return 0;
    return dudz < 0.0 ? -1 : +1;
}

std::vector<int> profile_labels(const DemProfiles& p, double threshold) {
    if (p.branch.size() == p.size()) return p.branch;
    std::vector<int> labels(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        labels[i] = branch_label(p.dudz.mean[i], p.T.mean[i], threshold);
    }
    return labels;
}

BranchSplit split_branches(const DemProfiles& p, double threshold) {
    p.validate();
    BranchSplit s;
    s.threshold = threshold;
    s.labels_recomputed = p.branch.size() != p.size();
    const std::vector<int> labels = profile_labels(p, threshold);
    s.compaction = build_branch(p, labels, BranchKind::Compaction);
    s.dilation = build_branch(p, labels, BranchKind::Dilation);
    return s;
}

}  // namespace bedwave::compare
