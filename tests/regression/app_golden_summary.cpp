// Outputs stay the same: re-runs the scenes of tests/data/golden/ (a short DEM + compare run
// and a short two-fluid run, a few seconds each on one core) and compares their summary.json
// recursively with the golden files written by an earlier build (tests/data/golden/README.md).
// Numbers agree to 1e-12 relative (fits: 1e-5, see tolerance_for), strings and booleans
// exactly, integers exactly; the keys that vary from run to run (timings, the version) are
// skipped.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "core/json.hpp"

namespace fs = std::filesystem;
namespace json = bedwave::json;

namespace {

const std::set<std::string> kVarying = {"wall_s",       "particle_steps_per_s", "version",
                                        "stage_wall_s", "observer_wall_s",      "projected_wall_s"};

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
    return s;
}

// 1e-12 relative, except the nonlinear least-squares fits (GSL multifit): their iterations run
// through BLAS, and with OpenBLAS (what apt picks for petsc-dev on an empty Debian 12 root,
// scripts/fresh_machine_check.sh) instead of the reference BLAS they converge to the same
// minimum within their tolerance but not to the same bits: up to 2.9e-7 relative measured on
// the fit parameters, their errors and the fitted phi_max. Everything else, the DEM included,
// matched to 1e-12 there.
double tolerance_for(const std::string& path) {
    const bool fit = path.find("rate_correction_fits") != std::string::npos ||
                     path.find("phi_max_fits") != std::string::npos;
    return fit ? 1e-5 : 1e-12;
}

// Appends one line per difference between got and want below `path`.
void diff(const json::Value& got, const json::Value& want, const std::string& path,
          const std::string& out_dir, std::vector<std::string>& d) {
    if (want.is_number() && got.is_number()) {
        if (want.is_number_integer() && got.is_number_integer()) {
            if (want.get<std::int64_t>() != got.get<std::int64_t>())
                d.push_back(path + ": integer differs");
            return;
        }
        const double a = got.get<double>(), b = want.get<double>();
        const double tol = tolerance_for(path);
        if (!(std::abs(a - b) <= tol * std::max(std::abs(a), std::abs(b))))
            d.push_back(path + ": " + json::dump(got) + " != golden " + json::dump(want));
        return;
    }
    if (got.type() != want.type()) {
        d.push_back(path + ": type differs (" + json::dump(got, 0) + " vs golden " +
                    json::dump(want, 0) + ")");
        return;
    }
    if (want.is_string()) {
        if (replace_all(got.get<std::string>(), out_dir, "@OUT@") != want.get<std::string>())
            d.push_back(path + ": \"" + got.get<std::string>() + "\" != golden \"" +
                        want.get<std::string>() + "\"");
    } else if (want.is_boolean()) {
        if (got.get<bool>() != want.get<bool>()) d.push_back(path + ": bool differs");
    } else if (want.is_array()) {
        if (got.size() != want.size()) {
            d.push_back(path + ": " + std::to_string(got.size()) + " elements, golden " +
                        std::to_string(want.size()));
            return;
        }
        for (std::size_t i = 0; i < want.size(); ++i)
            diff(got.at(i), want.at(i), path + "[" + std::to_string(i) + "]", out_dir, d);
    } else if (want.is_object()) {
        std::vector<std::string> gk, wk;
        for (const auto& [k, v] : got.items())
            if (!kVarying.count(k)) gk.push_back(k);
        for (const auto& [k, v] : want.items())
            if (!kVarying.count(k)) wk.push_back(k);
        // Keys may be added (summary.json keys are added to, never taken away: SPEC 6), so
        // the golden keys must appear, in their order, as a subsequence of the new ones.
        std::size_t at = 0;
        for (const auto& k : gk)
            if (at < wk.size() && k == wk[at]) ++at;
        if (at != wk.size()) d.push_back(path + ": a golden key is missing or out of order");
        for (const auto& k : wk)
            if (got.contains(k)) diff(got.at(k), want.at(k), path + "." + k, out_dir, d);
    }
}

json::Value run(const std::string& name) {
    const fs::path dir = fs::path(::testing::TempDir()) / ("bedwave_golden_" + name);
    fs::remove_all(dir);
    const std::string scene =
        std::string(BEDWAVE_SOURCE_DIR) + "/tests/data/golden/" + name + ".toml";
    const std::string cmd =
        std::string(BEDWAVE_BINARY) + " --quiet run " + scene + " --out " + dir.string() + " 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return json::parse_file((dir / "summary.json").string());
}

// The golden files were written by a writer that printed 6.0 as 6, so the comparison cannot
// tell integers from integral doubles; the counts are checked to be integers here.
void check(const std::string& name, const std::vector<std::string>& integer_paths) {
    const json::Value want = json::parse_file(std::string(BEDWAVE_SOURCE_DIR) +
                                              "/tests/data/golden/" + name + ".summary.json");
    const json::Value got = run(name);
    std::vector<std::string> d;
    diff(got, want, name, (fs::path(::testing::TempDir()) / ("bedwave_golden_" + name)).string(),
         d);
    for (const auto& line : d) ADD_FAILURE() << line;
    for (const auto& p : integer_paths)
        EXPECT_TRUE(json::at_path(got, p).is_number_integer()) << p << " is not an integer";
}

}  // namespace

TEST(GoldenSummary, ShortDemAndCompareRun) {
    check("dem_short", {"dem.particles", "dem.steps", "dem.wave.waves_in_box",
                        "dem.wave.branches.compaction_points"});
}

TEST(GoldenSummary, ShortDemRunWithSamplesBetweenSnapshots) {
    check("dem_sampled", {"dem.particles", "dem.steps", "dem.wave.waves_in_box",
                          "dem.wave.branches.compaction_points"});
}

TEST(GoldenSummary, ShortTwoFluidRun) {
    check("tfm_short", {"tfm.cells", "tfm.solver.steps", "tfm.continuation.points"});
}
