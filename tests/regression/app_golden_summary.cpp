// Outputs stay the same: re-runs the scenes of tests/data/golden/ (a short DEM + compare run
// and a short two-fluid run, a few seconds each on one core) and compares their summary.json
// recursively with the golden files written by an earlier build (tests/data/golden/README.md).
// Numbers agree to 1e-12 relative (fits: 1e-5, see tolerance_for), strings and booleans
// exactly, integers exactly; the keys that vary from run to run (timings, the version) are
// skipped. Every dataset of their results.h5 is compared too, with a digest (its shape, count,
// NaN count, sum, sum of |x|, sum of squares, min, max and 16 of its values) written by the
// earlier build: the files themselves (1.8 MB each for the DEM) stay out of the repository.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "core/h5.hpp"
#include "core/json.hpp"

namespace fs = std::filesystem;
namespace json = bedwave::json;

namespace {

const std::set<std::string> kVarying = {
    "wall_s",           "particle_steps_per_s",     "version", "stage_wall_s", "observer_wall_s",
    "projected_wall_s", "particle_steps_per_s_loop"};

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
                     path.find("phi_max_fits") != std::string::npos ||
                     path.find("/fits/") != std::string::npos;  // their results.h5 datasets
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

fs::path out_dir(const std::string& name) {
    return fs::path(::testing::TempDir()) / ("bedwave_golden_" + name);
}

// Timings, which differ between any two runs.
bool varying_dataset(const std::string& path) {
    return path.find("wall") != std::string::npos ||
           path.find("particle_steps_per_s") != std::string::npos;
}

// The digest of one numeric dataset (see the file comment).
json::Value digest(const bedwave::H5In& h5, const std::string& path) {
    json::Value d = json::Value::object();
    json::Value shape = json::Value::array();
    for (std::size_t n : h5.shape(path)) shape.push_back(static_cast<std::int64_t>(n));
    d["shape"] = shape;
    std::vector<double> x;
    if (h5.shape(path).size() == 2) {
        x = h5.read_2d(path).data;
    } else {
        x = h5.read(path);
    }
    double sum = 0.0, sum_abs = 0.0, sum_sq = 0.0, lo = INFINITY, hi = -INFINITY;
    std::int64_t nan = 0;
    for (double v : x) {
        if (std::isnan(v)) {
            ++nan;
            continue;
        }
        sum += v;
        sum_abs += std::abs(v);
        sum_sq += v * v;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    d["count"] = static_cast<std::int64_t>(x.size());
    d["nan"] = nan;
    d["sum"] = sum;
    d["sum_abs"] = sum_abs;
    d["sum_sq"] = sum_sq;
    d["min"] = lo;
    d["max"] = hi;
    json::Value pick = json::Value::array();
    const std::size_t k = std::min<std::size_t>(16, x.size());
    for (std::size_t i = 0; i < k; ++i) {
        const double v = x[k > 1 ? i * (x.size() - 1) / (k - 1) : 0];
        pick.push_back(std::isnan(v) ? json::Value() : json::Value(v));
    }
    d["values"] = pick;
    return d;
}

void walk(const bedwave::H5In& h5, const std::string& group, json::Value& out) {
    for (const std::string& m : h5.list(group)) {
        const std::string path = (group == "/" ? "/" : group + "/") + m;
        if (h5.is_group(path)) {
            walk(h5, path, out);
        } else if (h5.is_dataset(path) && !varying_dataset(path)) {
            try {
                out[path] = digest(h5, path);
            } catch (const std::exception&) {
                out[path] = "not numeric";
            }
        }
    }
}

json::Value results_digest(const fs::path& h5_file) {
    const bedwave::H5In h5(h5_file.string());
    json::Value out = json::Value::object();
    walk(h5, "/", out);
    return out;
}

// Every golden dataset is in the new file with the same digest (datasets may be added). A sum
// is compared relative to the sum of |x| (it may cancel to near zero).
void diff_results(const json::Value& got, const json::Value& want, const std::string& path,
                  std::vector<std::string>& d) {
    for (const auto& [ds, w] : want.items()) {
        if (!got.contains(ds)) {
            d.push_back(path + ds + ": dataset missing");
            continue;
        }
        const json::Value& g = got.at(ds);
        if (!w.is_object() || !g.is_object()) {
            if (g != w) d.push_back(path + ds + ": differs");
            continue;
        }
        const double tol = tolerance_for(ds);
        const double scale = std::max(json::number_or_nan(w.at("sum_abs")), 0.0);
        for (const char* key : {"shape", "count", "nan"})
            if (g.at(key) != w.at(key)) d.push_back(path + ds + ": " + key + " differs");
        for (const char* key : {"sum", "sum_abs", "sum_sq", "min", "max"}) {
            const double a = json::number_or_nan(g.at(key)), b = json::number_or_nan(w.at(key));
            const double ref = std::string(key) == "sum" ? scale : std::abs(b);
            if (!(a == b || (std::isnan(a) && std::isnan(b)) ||
                  std::abs(a - b) <= tol * std::max(std::abs(a), ref)))
                d.push_back(path + ds + ": " + key + " " + json::dump(g.at(key)) + " != golden " +
                            json::dump(w.at(key)));
        }
        const auto& gv = g.at("values");
        const auto& wv = w.at("values");
        if (gv.size() != wv.size()) {
            d.push_back(path + ds + ": values differ in number");
            continue;
        }
        for (std::size_t i = 0; i < wv.size(); ++i) {
            const double a = json::number_or_nan(gv.at(i)), b = json::number_or_nan(wv.at(i));
            const bool both_nan = std::isnan(a) && std::isnan(b);
            if (!both_nan && !(std::abs(a - b) <= tol * std::max(std::abs(a), std::abs(b))))
                d.push_back(path + ds + ": value " + std::to_string(i) + " " +
                            json::dump(gv.at(i)) + " != golden " + json::dump(wv.at(i)));
        }
    }
}

// The results.h5 of the run against tests/data/golden/<name>.results.json. With
// BEDWAVE_WRITE_GOLDEN_DIGESTS=DIR set, the digest of DIR/<name>/results.h5 (the run of an
// earlier build) is written there instead (tests/data/golden/README.md).
void check_results(const std::string& name) {
    const std::string golden =
        std::string(BEDWAVE_SOURCE_DIR) + "/tests/data/golden/" + name + ".results.json";
    if (const char* src = std::getenv("BEDWAVE_WRITE_GOLDEN_DIGESTS")) {
        json::write_file(golden, results_digest(fs::path(src) / name / "results.h5"));
        GTEST_SKIP() << "wrote " << golden;
    }
    std::vector<std::string> d;
    diff_results(results_digest(out_dir(name) / "results.h5"), json::parse_file(golden), name + ":",
                 d);
    for (const auto& line : d) ADD_FAILURE() << line;
}

json::Value run(const std::string& name) {
    const fs::path dir = out_dir(name);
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
    diff(got, want, name, out_dir(name).string(), d);
    for (const auto& line : d) ADD_FAILURE() << line;
    for (const auto& p : integer_paths)
        EXPECT_TRUE(json::at_path(got, p).is_number_integer()) << p << " is not an integer";
    check_results(name);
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
