#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <unistd.h>

#include "compare/analysis.hpp"
#include "compare/profiles.hpp"
#include "core/errors.hpp"
#include "core/h5.hpp"
#include "core/scene.hpp"
#include "tests/unit/compare_synthetic.hpp"

using namespace bedwave;
using namespace bedwave::compare;

namespace {
std::string temp_h5(const char* name) {
    return (std::filesystem::temp_directory_path() /
            (std::string("bedwave_compare_") + name + "_" + std::to_string(::getpid()) + ".h5"))
        .string();
}
}  // namespace

// A small results.h5 laid out as the dem stage writes it (docs/outputs.md) reads back exactly.
TEST(CompareProfilesIo, RoundTrip) {
    const DemProfiles s = test::Synthetic{}.build();
    const std::string path = temp_h5("rt");
    {
        H5Out out(path);
        const std::string b = "/dem/profiles/";
        out.write(b + "z", s.z);
        auto put = [&](const std::string& name, const ProfileField& f, double rel_std) {
            out.write(b + name, f.mean);
            std::vector<double> sd;
            for (double x : f.mean) sd.push_back(rel_std * std::fabs(x));
            out.write(b + name + "_std", sd);
        };
        put("phi", s.phi, 0.01);
        put("u_z", s.u_z, 0.1);
        put("T", s.T, 0.05);
        put("sigma_xx", s.sigma_xx, 0.02);
        put("sigma_yy", s.sigma_yy, 0.02);
        put("sigma_zz", s.sigma_zz, 0.02);
        put("pressure", s.pressure, 0.02);
        put("g_contact", s.g_contact, 0.03);
        put("dudz", s.dudz, 0.2);
        put("dudz_over_sqrtT", s.dudz_over_sqrtT, 0.2);
        std::vector<int> br(s.size(), 0);
        br[5] = -1;
        out.write(b + "branch", br);
        out.set_attribute("/", "scene", std::string("[particles]\nrestitution = 0.8\n"));
    }
    const DemProfiles r = read_dem_profiles(path);
    ASSERT_EQ(r.size(), s.size());
    for (std::size_t i = 0; i < r.size(); ++i) {
        EXPECT_DOUBLE_EQ(r.phi.mean[i], s.phi.mean[i]);
        EXPECT_DOUBLE_EQ(r.T.std[i], 0.05 * s.T.mean[i]);
        EXPECT_DOUBLE_EQ(r.pressure.mean[i], s.pressure.mean[i]);
        EXPECT_DOUBLE_EQ(r.dudz.mean[i], s.dudz.mean[i]);
        EXPECT_EQ(r.branch[i], i == 5 ? -1 : 0);
    }
    EXPECT_TRUE(r.T_xx.mean.empty());  // optional and absent
    EXPECT_EQ(read_scene_text(path), "[particles]\nrestitution = 0.8\n");
    std::filesystem::remove(path);
}

// Older or partial files: pressure rebuilt from the sigmas, du_z/dz from u_z.
TEST(CompareProfilesIo, RebuildsMissingFields) {
    const DemProfiles s = test::Synthetic{}.build();
    const std::string path = temp_h5("partial");
    {
        H5Out out(path);
        const std::string b = "/dem/profiles/";
        out.write(b + "z", s.z);
        out.write(b + "phi", s.phi.mean);
        out.write(b + "u_z", s.u_z.mean);
        out.write(b + "T", s.T.mean);
        out.write(b + "sigma_xx", s.sigma_xx.mean);
        out.write(b + "sigma_yy", s.sigma_yy.mean);
        out.write(b + "sigma_zz", s.sigma_zz.mean);
    }
    const DemProfiles r = read_dem_profiles(path);
    EXPECT_TRUE(r.branch.empty());
    EXPECT_EQ(read_scene_text(path), "");
    for (std::size_t i = 0; i < r.size(); ++i) {
        EXPECT_NEAR(r.pressure.mean[i], s.pressure.mean[i], 1e-14);
        EXPECT_NEAR(r.dudz.mean[i], s.dudz.mean[i], 1e-12);
        EXPECT_NEAR(r.dudz_over_sqrtT.mean[i], s.dudz_over_sqrtT.mean[i], 1e-12);
    }
    std::filesystem::remove(path);
}

TEST(CompareProfilesIo, MissingProfilesIsInputError) {
    const std::string path = temp_h5("empty");
    {
        H5Out out(path);
        out.write("/dem/summary_dummy", std::vector<double>{1.0});
    }
    EXPECT_THROW(read_dem_profiles(path), InputError);
    std::filesystem::remove(path);
}

// The effective scene stored in results.h5 gives e and the g0 list (the quickstart scene with
// particles.restitution overridden, so the value cannot come from the defaults).
TEST(CompareProfilesIo, OptionsFromStoredScene) {
    const Scene sc = parse_scene_file(
        std::string(BEDWAVE_SOURCE_DIR) + "/cases/quickstart.toml",
        {{"particles.restitution", "0.77"}, {"compare.g0_models", "[\"bagnold\", \"torquato\"]"}});
    const std::string path = temp_h5("scene");
    {
        H5Out out(path);
        out.set_attribute("/", "scene", write_scene_toml(sc));
    }
    const CompareOptions o = options_from_results(path);
    EXPECT_DOUBLE_EQ(o.restitution, 0.77);
    ASSERT_EQ(o.g0_models.size(), 2u);
    EXPECT_EQ(o.g0_models[1], "torquato");
    std::filesystem::remove(path);
}
