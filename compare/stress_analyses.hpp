// The paper's missing analyses of the stress tensor (issue 15 item 4): its appendix (normal-
// stress differences: a Burnett-order estimate, and a sheared bed) and the tensile strength of
// its cohesive beds against Rumpf. Each runs on the averaged DEM profile only when it applies,
// and says why not otherwise; each number carries its standard error by the block bootstrap
// of the dem stage, exactly as the rest of the comparison (compare/replica_errors.hpp): the
// analyses are repeated on every resampled profile of /dem/bootstrap and sem = sqrt(c) sd_j.
//
// 1. Burnett estimate (always, given the stress; paper appendix, closures/burnett.hpp): per
//    profile point estimate = C phi lambda^2 (du_z/dz)^2 with C = closures::kBurnettC = 1 and
//    Enskog's lambda = 1/(6 sqrt(2) phi g0_CS(phi)), against the measured sigma_zz - sigma_xx;
//    ratio = |sigma_zz - sigma_xx| / estimate (C's sign is not known, so magnitudes are
//    compared). Numbers: the maxima over z of |estimate| and of |sigma_zz - sigma_xx|, their
//    ratio (measured over estimate) and its log10, the median of the per-point ratio on each
//    branch, and the z-mean of (sigma_zz - sigma_xx)/(Tr(sigma)/3) per branch and over the
//    profile (the paper's "not a strong function of inelasticity": compare it between runs of
//    e = 1 and e < 1).
// 2. Normal-stress differences (always, given the stress): sigma_zz - sigma_xx and sigma_xx -
//    sigma_yy per point, their z-means on each branch and over the profile, and the ratio of
//    the magnitudes of the means |<sigma_xx - sigma_yy>| / |<sigma_zz - sigma_xx>| (appendix
//    case ii: much smaller than 1 in a sheared bed). With Lees-Edwards shear (box.shear_rate
//    = du_x/dy != 0) also the shear viscosity mu_shear = -sigma_xy / shear_rate per point
//    (the stress is compression-positive, SPEC 2.5, so simple shear has sigma_xy = -mu du_x/dy)
//    and its z-mean, against KTGM's mu_s at the local (phi, T) of every g0 model
//    (compare/ktgm_eval.hpp): the ratio of the z-means over the points KTGM is valid at, and
//    the median of the per-point ratio. And the Burnett-order estimate of sigma_xx - sigma_yy
//    that the imposed gradient gives, C phi lambda^2 (du_x/dy)^2 (the form of 1. with the
//    applied shear rate for du_z/dz: the appendix attributes an xx - yy difference of the
//    sheared bed to "Burnett order effects and/or collisional anisotropy"), against the
//    measured |sigma_xx - sigma_yy|: the same numbers as 1. (maxima, their ratio and log10,
//    the per-branch medians of the per-point ratio).
// 3. Tensile strength (Bo > 0; paper Sec. on cohesion, Rumpf 1962, closures/rumpf.hpp): the
//    most negative Tr(sigma)/3 of the averaged profile, where and at which phi; the measured
//    strength -min Tr(sigma)/3 when it is negative ("tensile"), Rumpf's (9/8)(phi/(1 - phi))
//    F_max at that phi and at the plateau phi (F_max = Bo pi/6, the force at contact), and
//    Rumpf over measured (the paper: about ten) and its log10.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "closures/burnett.hpp"
#include "compare/analysis.hpp"
#include "compare/profiles.hpp"
#include "core/json.hpp"

namespace bedwave {
class H5Out;
struct Scene;
}  // namespace bedwave

namespace bedwave::compare {

struct StressOptions {
    double restitution = 0.9;  // e of the DEM (KTGM's mu_s)
    double shear_rate = 0.0;   // box.shear_rate of the DEM run, du_x/dy
    double bond_number = 0.0;  // particles.bond_number of the DEM run
    std::vector<std::string> g0_models = {"carnahan-starling"};  // KTGM mu_s of the sheared bed
    std::optional<double> phi_max;                               // as CompareOptions::phi_max
    double burnett_C = closures::kBurnettC;
    double rate_threshold = 0.02;  // branch labels of profiles that have none (SPEC 2.6)
};

// The DEM run's shear rate and Bond number from its effective scene, e, the g0 models,
// phi_max and the rate threshold from the comparison's options.
StressOptions stress_options(const Scene& dem_scene, const CompareOptions& compare);

inline constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

// One number over the points of each branch and over the whole profile.
struct ByScope {
    double compaction = kNoValue, dilation = kNoValue, all = kNoValue;
};

// A measured stress difference against its Burnett-order estimate, point by point: |measured|
// / estimate per point (NaN where the estimate is not > 0), the maxima over z of |estimate|
// and of |measured|, their ratio (measured over estimate) and its log10, and the median of the
// per-point ratio on each branch (all: of both).
struct AgainstEstimate {
    std::vector<double> ratio;
    double max_abs_estimate = kNoValue, max_abs_measured = kNoValue, ratio_of_maxima = kNoValue;
    // log10 of the ratio: its resamples spread over orders of magnitude with a long upper
    // tail, so whether it is "an order of magnitude" is judged on this scale.
    double log10_ratio_of_maxima = kNoValue;
    ByScope median_ratio;
};

// sigma_zz - sigma_xx against C phi lambda^2 (du_z/dz)^2 (the AgainstEstimate numbers).
struct BurnettAnalysis : AgainstEstimate {
    bool applies = false;
    std::string reason;  // why not, when !applies
    double C = 1.0;
    // Per profile point (NaN where phi is outside (0, 1)).
    std::vector<double> mean_free_path, estimate, measured, measured_over_pressure;
    ByScope normalised_difference;  // z-mean of (sigma_zz - sigma_xx)/(Tr(sigma)/3)
    std::size_t points_compaction = 0, points_dilation = 0;
};

struct KtgmShearViscosity {
    std::string g0_model;
    std::vector<double> mu_s, ratio;  // per point; NaN where KTGM is masked (phi >= phi_max)
    std::vector<int> valid;
    std::size_t points = 0;            // valid points with a finite ratio
    double mean_mu_s = kNoValue;       // z-mean of KTGM's mu_s over those points
    double ratio_of_means = kNoValue;  // z-mean of mu_shear over them / mean_mu_s
    double median_ratio = kNoValue;    // median of the per-point mu_shear / mu_s
};

struct ShearViscosityAnalysis {
    bool applies = false;
    std::string reason;
    double shear_rate = 0.0;
    std::vector<double> mu_shear;  // -sigma_xy / shear_rate per point
    double mean_mu_shear = kNoValue;
    std::vector<KtgmShearViscosity> ktgm;  // in StressOptions::g0_models order
    // C phi lambda^2 (du_x/dy)^2 per point (NaN where phi is outside (0, 1)), and the measured
    // sigma_xx - sigma_yy against it.
    std::vector<double> burnett_xx_yy;
    AgainstEstimate xx_yy_against_burnett;
};

struct NormalStressAnalysis {
    bool applies = false;
    std::string reason;
    std::vector<double> zz_minus_xx, xx_minus_yy;  // per point
    ByScope mean_zz_minus_xx, mean_xx_minus_yy;
    ByScope xx_yy_over_zz_xx;  // |mean xx - yy| / |mean zz - xx|
    ShearViscosityAnalysis shear;
};

struct TensileAnalysis {
    bool applies = false;
    std::string reason;
    double bond_number = 0.0, force_at_contact = 0.0;  // Bo, F_max = Bo pi/6
    bool tensile = false;  // the averaged Tr(sigma)/3 goes negative somewhere
    std::size_t at = 0;    // profile point of the most negative Tr(sigma)/3
    double min_pressure = kNoValue, z_at_min = kNoValue, phi_at_min = kNoValue;
    int branch_at_min = 0;          // -1 compaction, +1 dilation, 0 neither
    double measured = kNoValue;     // -min Tr(sigma)/3: the tensile strength when tensile
    double rumpf = kNoValue;        // at phi_at_min
    double phi_plateau = kNoValue;  // SPEC 2.6 (core/wave_shape.hpp)
    double rumpf_at_plateau = kNoValue;
    double ratio = kNoValue;            // rumpf / measured (NaN unless measured > 0)
    double log10_ratio = kNoValue;      // (as BurnettAnalysis::log10_ratio_of_maxima)
    std::vector<double> rumpf_profile;  // Rumpf at the local phi of each point
};

struct StressAnalyses {
    StressOptions options;
    std::vector<double> z;
    std::vector<int> branch;  // the labels used (stored, or recomputed by the SPEC 2.6 rule)
    BurnettAnalysis burnett;
    NormalStressAnalysis normal;
    TensileAnalysis tensile;
};

// Throws closures::DomainError for an unknown g0 model (as analyse() does).
StressAnalyses analyse_stresses(const DemProfiles& profiles, const StressOptions& options);

// The numbers that carry a standard error, as a tree under "burnett", "normal_stresses",
// "tensile" (only for the analyses that apply): what the replicas are compared on.
json::Value stress_numbers(const StressAnalyses& a);

struct StressErrors {
    std::size_t resamples = 0;  // 0: no replicas, no errors
    double variance_correction = 1.0;
    std::size_t failed_replicas = 0;
    std::vector<StressAnalyses> replicas;  // failed ones default
    std::vector<bool> replica_ok;
    json::Value sem = json::Value::object();  // replica_sem_tree of stress_numbers()
};

// analyse_stresses() on every replica with `options`, the sems of stress_numbers(full).
// variance_correction as compare_errors() takes it.
StressErrors stress_errors(const StressAnalyses& full, const std::vector<DemProfiles>& replicas,
                           const StressOptions& options, double variance_correction);

// /compare/burnett/..., /compare/normal_stresses/..., /compare/tensile/...: the per-point
// arrays (each with <name>_sem when `errors` has replicas) and, on each group, the attributes
// applies (1/0) and reason.
void write_stress_analyses(H5Out& out, const StressAnalyses& a, const StressErrors* errors);

// {"burnett": {...}, "normal_stresses": {...}, "tensile": {...}} for summary.json "compare":
// "applies" and, when false, "reason"; the analysis' parameters; every number of
// stress_numbers() as {"value", "sem"} (sem from `sem`, null without it).
json::Value stress_summary(const StressAnalyses& a, const json::Value& sem);

}  // namespace bedwave::compare
