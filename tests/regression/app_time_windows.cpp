// dem.time_windows (the wave per time window, summary dem.windows and /dem/windows): the short
// golden DEM scene (tests/data/golden/dem_short.toml, a wave still growing over its 10 time
// units) run through the command line with 1, 2 and 5 windows.
//
// What could be wrong and is checked:
// - the windows tile the averaging window: the first starts where the spin-up ended, each ends
//   where the next starts, the last at the last snapshot;
// - two windows are exactly the two halves of the stationarity check (the same parts of the
//   same snapshots with the same correlation time: equal bit for bit);
// - results.h5 holds the same numbers as summary.json;
// - the report draws the figure and the table, and says the growing wave still changes;
// - 1 window (the default) writes none.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "core/h5.hpp"
#include "core/json.hpp"

namespace fs = std::filesystem;
using bedwave::json::Value;

namespace {

fs::path run_windows(int windows) {
    const fs::path out =
        fs::path(::testing::TempDir()) / ("bedwave_time_windows_" + std::to_string(windows));
    fs::remove_all(out);
    const std::string cmd = std::string(BEDWAVE_BINARY) + " --quiet run " + BEDWAVE_SOURCE_DIR +
                            "/tests/data/golden/dem_short.toml --out " + out.string() +
                            " --set dem.time_windows=" + std::to_string(windows) +
                            " --set 'scene.stages=[\"dem\",\"report\"]' 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return out;
}

std::vector<double> numbers(const Value& a) {
    std::vector<double> v;
    for (const auto& x : a) v.push_back(x.get<double>());
    return v;
}

}  // namespace

TEST(TimeWindows, TileTheWindowAndTwoAreTheStationarityHalves) {
    {
        const fs::path out = run_windows(1);
        const auto s = bedwave::json::parse_file((out / "summary.json").string());
        EXPECT_FALSE(s.at("dem").contains("windows"));
    }
    {
        const fs::path out = run_windows(2);
        const auto s = bedwave::json::parse_file((out / "summary.json").string());
        const Value& d = s.at("dem");
        ASSERT_TRUE(d.contains("windows"));
        for (const char* k : {"speed", "amplitude", "phi_plateau"}) {
            const std::vector<double> v = numbers(d.at("windows").at(k).at("value"));
            ASSERT_EQ(v.size(), 2u) << k;
            EXPECT_EQ(v[0], d.at("stationarity").at(k).at("first_half").get<double>()) << k;
            EXPECT_EQ(v[1], d.at("stationarity").at(k).at("second_half").get<double>()) << k;
        }
    }
    const fs::path out = run_windows(5);
    const auto s = bedwave::json::parse_file((out / "summary.json").string());
    const Value& d = s.at("dem");
    const Value& w = d.at("windows");
    EXPECT_EQ(w.at("count").get<int>(), 5);
    const std::vector<double> b = numbers(w.at("t_begin")), e = numbers(w.at("t_end"));
    ASSERT_EQ(b.size(), 5u);
    ASSERT_EQ(e.size(), 5u);
    EXPECT_DOUBLE_EQ(b.front(), d.at("t_spinup_used").get<double>());
    for (std::size_t k = 0; k + 1 < b.size(); ++k) {
        EXPECT_EQ(e[k], b[k + 1]) << k;
        EXPECT_GT(e[k], b[k]) << k;
    }
    // The last snapshot: spin-up 10 + averaging 10 (the snapshot times carry the steps'
    // round-off, 1e-3 of a time unit is far below one snapshot interval).
    EXPECT_NEAR(e.back(), 20.0, 1e-2);
    const bedwave::H5In h5((out / "results.h5").string());
    for (const char* k : {"speed", "amplitude", "phi_plateau", "plug_fraction"}) {
        const std::vector<double> v = numbers(w.at(k).at("value")), se = numbers(w.at(k).at("sem"));
        ASSERT_EQ(v.size(), 5u) << k;
        EXPECT_EQ(h5.read(std::string("/dem/windows/") + k + "/value"), v) << k;
        EXPECT_EQ(h5.read(std::string("/dem/windows/") + k + "/sem"), se) << k;
    }
    for (double x : numbers(w.at("speed").at("sem"))) EXPECT_TRUE(std::isfinite(x) && x > 0.0);
    std::ifstream f(out / "report.md");
    const std::string md((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    EXPECT_NE(md.find("the wave per time window"), std::string::npos);
    EXPECT_NE(md.find("The wave per time window (dem.windows)"), std::string::npos);
    // The golden scene's wave slows from 0.56 to 0.49 over its 10 time units (growing).
    EXPECT_NE(md.find("the wave still changes over the window"), std::string::npos);
}
