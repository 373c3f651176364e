// Compaction / dilation branches of the averaged wave (SPEC 2.6 and 5; paper Sec. IV): the
// compaction branch is where du_z/dz < 0 (the rear of the void, particles piling up), the
// dilation branch where du_z/dz > 0. Points with |du_z/dz| < threshold sqrt(T) belong to
// neither. Each branch is ordered by phi so that the two can be compared at equal phi.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "compare/profiles.hpp"

namespace bedwave::compare {

enum class BranchKind { Compaction = -1, Dilation = +1 };
std::string branch_name(BranchKind k);  // "compaction" / "dilation"

// Per-point data of one branch; every *_std is the first-order propagated snapshot std.
struct Branch {
    BranchKind kind = BranchKind::Compaction;
    std::vector<std::size_t> index;  // profile point of each entry
    std::vector<double> phi, phi_std, T, T_std;
    std::vector<double> pressure, pressure_std;                    // Tr(sigma)/3
    std::vector<double> reduced_pressure, reduced_pressure_std;    // Tr(sigma)/(3 phi T)
    std::vector<double> sigma_zz_minus_p, sigma_zz_minus_p_std;    // sigma_zz - Tr(sigma)/3
    std::vector<double> normal_difference, normal_difference_std;  // sigma_zz - sigma_xx
    // sigma_zz / sigma_xx and sigma_yy / sigma_xx (paper: sigma_zz > sigma_xx = sigma_yy on the
    // compaction branch); NaN where sigma_xx is 0 or a component was not observed.
    std::vector<double> sigma_zz_over_xx, sigma_yy_over_xx;
    std::vector<double> g_contact, g_contact_std;  // NaN when not observed
    std::vector<double> dudz, dudz_std;
    std::vector<double> rate, rate_std;  // (du_z/dz)/sqrt(T)
    std::size_t size() const { return index.size(); }
};

struct BranchSplit {
    Branch compaction, dilation;
    bool labels_recomputed = false;  // the stored labels were missing
    double threshold = 0.02;         // |du_z/dz| < threshold sqrt(T) -> neither
    const Branch& get(BranchKind k) const {
        return k == BranchKind::Compaction ? compaction : dilation;
    }
};

// Branch label of one point by the SPEC 2.6 rule.
int branch_label(double dudz, double T, double threshold = 0.02);

// The label of every profile point: the stored ones, or the SPEC 2.6 rule when the profile
// has none.
std::vector<int> profile_labels(const DemProfiles& p, double threshold = 0.02);

// Split using the stored labels, or the SPEC 2.6 rule when the profile has none.
BranchSplit split_branches(const DemProfiles& p, double threshold = 0.02);

// The profile points `index` (in that order) as a Branch of the given kind: what
// split_branches() builds for each branch, for analyses over another point set (the whole
// profile in z order, compare/stress_analyses.hpp). Indices must be < p.size().
Branch branch_of_points(const DemProfiles& p, std::vector<std::size_t> index, BranchKind kind);

}  // namespace bedwave::compare
