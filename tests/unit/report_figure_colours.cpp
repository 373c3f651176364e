// The colours a figure gives its series that have no style of their own (report_doc's
// series_colour): a sweep of five to ten points drew its fifth point in the first one's colour
// (gnuplot's default line types, two of which each band-and-line series took), and the bands
// were grey. Each series now keeps one colour for its band and its line, ten apart.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "report/report_doc.hpp"

using namespace bedwave;
using namespace bedwave::report::detail;
namespace fs = std::filesystem;

namespace {

Series band_series(int k) {
    Series s("point " + std::to_string(k), {0.0, 1.0, 2.0}, {1.0 * k, 1.0 * k + 0.5, 1.0 * k},
             {0.1, 0.1, 0.1}, true);
    s.band = true;
    return s;
}

// The "lc rgb '#......'" colours in the order the plot commands name them.
std::vector<std::string> colours_in(const fs::path& gp) {
    std::ifstream in(gp);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    // The SVG part only (the PNG part repeats it).
    const std::string svg = text.substr(0, text.find("reset\n"));
    std::vector<std::string> out;
    const std::regex re("lc rgb '(#[0-9a-f]{6})'");
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator();
         ++it)
        out.push_back((*it)[1]);
    return out;
}

// Draws f with a report's figure sink in a fresh scratch directory and returns the colours its
// gnuplot file names; nullopt when gnuplot is not on PATH.
std::optional<std::vector<std::string>> drawn_colours(const Figure& f) {
    const fs::path d = fs::temp_directory_path() / ("bedwave_colours_" + f.name);
    fs::remove_all(d);
    fs::create_directories(d);
    FigureSink sink = make_sink(d, false, nullptr);
    if (!sink.gnuplot_found) return std::nullopt;
    Section s;
    if (!sink.add(s, f)) ADD_FAILURE() << "figure " << f.name << " not drawn";
    std::vector<std::string> c = colours_in(d / "figures" / (f.name + ".gp"));
    fs::remove_all(d);
    return c;
}

}  // namespace

TEST(ReportFigureColours, TenSeriesGetTenColoursThenTheyRepeat) {
    std::set<std::string> seen;
    for (std::size_t k = 0; k < 10; ++k) seen.insert(series_colour(k));
    EXPECT_EQ(seen.size(), 10u);
    EXPECT_EQ(series_colour(10), series_colour(0));
    // A styled series keeps its own style and takes no colour from the others' count.
    EXPECT_EQ(series_colour(0).rfind("lc rgb '#", 0), 0u);
}

TEST(ReportFigureColours, EachBandSeriesOfASweepHasItsOwnColourForBandAndLine) {
    Figure f;
    f.name = "six";
    f.xlabel = "x";
    f.ylabel = "y";
    for (int k = 0; k < 6; ++k) f.series.push_back(band_series(k));
    // A styled series between them does not shift the unstyled ones' colours.
    Series styled("model", {0.0, 2.0}, {0.0, 0.0}, {}, true);
    styled.style = "lc rgb '#123456' dt 2";
    f.series.insert(f.series.begin() + 2, styled);
    const auto drawn = drawn_colours(f);
    if (!drawn) GTEST_SKIP() << "gnuplot not on PATH";
    const std::vector<std::string>& c = *drawn;
    // Band and line per unstyled series, the styled one once: 6 x 2 + 1.
    ASSERT_EQ(c.size(), 13u);
    std::set<std::string> lines;
    std::size_t i = 0;
    for (int k = 0; k < 6; ++k) {
        if (k == 2) {
            EXPECT_EQ(c[i++], "#123456");
        }
        EXPECT_EQ(c[i], c[i + 1]) << "band and line of series " << k;
        EXPECT_EQ("lc rgb '" + c[i] + "'", series_colour(static_cast<std::size_t>(k)));
        lines.insert(c[i]);
        i += 2;
    }
    EXPECT_EQ(lines.size(), 6u);
}

TEST(ReportFigureColours, AStackedFigureKeepsASeriesColourFromPanelToPanel) {
    Figure f;
    f.name = "stacked";
    f.xlabel = "z";
    for (int p = 0; p < 3; ++p) {
        Panel panel;
        panel.ylabel = "q" + std::to_string(p);
        for (int k = 0; k < 5; ++k) panel.series.push_back(band_series(k));
        f.panels.push_back(panel);
    }
    f.key_panel = 0;
    const auto drawn = drawn_colours(f);
    if (!drawn) GTEST_SKIP() << "gnuplot not on PATH";
    const std::vector<std::string>& c = *drawn;
    ASSERT_EQ(c.size(), 3u * 5u * 2u);
    for (std::size_t p = 1; p < 3; ++p)
        for (std::size_t j = 0; j < 10; ++j) EXPECT_EQ(c[p * 10 + j], c[j]) << "panel " << p;
    // The fifth point is not drawn in the first one's colour.
    EXPECT_NE(c[8], c[0]);
}
