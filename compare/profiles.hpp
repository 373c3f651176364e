// Averaged DEM travelling-wave profiles as the comparison layer sees them (SPEC section 5):
// the co-travelling ensemble means and snapshot standard deviations written by the dem stage
// to results.h5 under /dem/profiles (docs/outputs.md). Independent of dem/ on purpose: the
// comparison works from the file alone.
#pragma once

#include <string>
#include <vector>

namespace bedwave::compare {

// Mean and snapshot standard deviation of one observable on the profile points.
struct ProfileField {
    std::vector<double> mean;
    std::vector<double> std;  // empty or all zero when unknown
    double std_at(std::size_t i) const { return i < std.size() ? std[i] : 0.0; }
};

struct DemProfiles {
    std::vector<double> z;  // co-travelling coordinate on one wavelength
    ProfileField phi, u_z, T, T_xx, T_yy, T_zz;
    ProfileField sigma_xx, sigma_yy, sigma_zz, pressure;  // pressure = Tr(sigma)/3
    // The shear stress of a Lees-Edwards run (du_x/dy = box.shear_rate): compression-positive
    // like the rest, so simple shear gives sigma_xy = -mu du_x/dy. Empty in files without it.
    ProfileField sigma_xy;
    ProfileField g_contact, dudz, dudz_over_sqrtT;
    std::vector<int> branch;  // -1 compaction, +1 dilation, 0 neither; empty = not stored

    std::size_t size() const { return z.size(); }

    // Synthetic / externally built profiles on a periodic grid z (spacing uniform, period
    // z.back() - z.front() + dz). Computes pressure = Tr(sigma)/3, du_z/dz by periodic central
    // differences (as the DEM observer does, SPEC 2.6), and du_z/dz / sqrt(T). Standard
    // deviations are left empty, branch labels empty (recomputed by split_branches()).
    static DemProfiles from_fields(std::vector<double> z, std::vector<double> phi,
                                   std::vector<double> u_z, std::vector<double> T,
                                   std::vector<double> sigma_xx, std::vector<double> sigma_yy,
                                   std::vector<double> sigma_zz, std::vector<double> g_contact);

    // Throws InputError when the required fields (phi, T, pressure or the sigmas, dudz or u_z)
    // are missing or their lengths differ from z.
    void validate() const;

  private:
    void validate_lengths_for_synthetic() const;
};

// Read /dem/profiles/* from results.h5. Missing optional fields stay empty; a missing pressure
// is rebuilt from the sigmas, a missing dudz from u_z. Throws InputError naming the file.
DemProfiles read_dem_profiles(const std::string& results_h5);

// The block-bootstrap resamples of the profiles (/dem/bootstrap/<field>, R rows x points, and
// /dem/bootstrap/branch), one DemProfiles each, as read_dem_profiles() would give for a run
// made of those blocks; their *_std are the full profile's. Empty when the file has no
// /dem/bootstrap (older files, one block). Throws InputError for inconsistent shapes.
std::vector<DemProfiles> read_dem_replicas(const std::string& results_h5);

// The factor (>= 1) by which the dem stage multiplies every bootstrap variance (attribute
// "variance_correction" on /dem/bootstrap, summary dem.errors.variance_correction); NaN when
// the file does not carry it.
double read_replica_variance_correction(const std::string& results_h5);

// The effective scene text stored as the "scene" attribute on "/" ("" when absent).
std::string read_scene_text(const std::string& results_h5);

}  // namespace bedwave::compare
