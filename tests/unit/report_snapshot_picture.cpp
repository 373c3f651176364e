// The snapshot picture (report/snapshot_picture.hpp): the sphere renderer's geometry,
// occlusion, periodic copies and colour scale, and the picture of a small particles.h5.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "core/h5.hpp"
#include "report/snapshot_picture.hpp"

namespace bc = bedwave::report;
namespace fs = std::filesystem;

TEST(SnapshotPicture, ColourScaleIsWhiteAtZeroAndSaturatesAtTheEnds) {
    const auto w = bc::diverging_colour(0.0, 1.0);
    EXPECT_DOUBLE_EQ(w[0], 1.0);
    EXPECT_DOUBLE_EQ(w[1], 1.0);
    EXPECT_DOUBLE_EQ(w[2], 1.0);
    const auto up = bc::diverging_colour(5.0, 1.0), down = bc::diverging_colour(-5.0, 1.0);
    EXPECT_GT(up[0], up[2]);                        // red for rising
    EXPECT_GT(down[2], down[0]);                    // blue for falling
    EXPECT_EQ(bc::diverging_colour(1.0, 1.0), up);  // clamped beyond umax
}

TEST(SnapshotPicture, SphereCoversItsDiscAndTheNearerSphereWins) {
    // Two spheres at the same (x, z), the red one nearer the viewer (smaller y).
    const std::vector<double> pos{2.0, 3.0, 2.0, 2.0, 1.0, 2.0};
    const std::vector<double> u{-1.0, 1.0};
    const int ppd = 20;
    const auto img = bc::render_spheres(pos, u, 1.0, {4.0, 4.0, 4.0}, ppd);
    ASSERT_EQ(img.width, 80);
    ASSERT_EQ(img.height, 80);
    const auto c = img.at(40, 40);  // centre: the red sphere
    EXPECT_GT(c[0], c[2]);
    // Outside the disc (radius 10 px): background white.
    const auto bg = img.at(40, 40 + 12);
    EXPECT_EQ(bg[0], 255);
    EXPECT_EQ(bg[1], 255);
    EXPECT_EQ(bg[2], 255);
    // Inside the disc near its rim: covered (not white).
    const auto rim = img.at(40, 40 + 8);
    EXPECT_FALSE(rim[0] == 255 && rim[1] == 255 && rim[2] == 255);
    // Count covered pixels: the disc area pi r^2 = 314 within the pixelisation (+-5 %).
    int covered = 0;
    for (int r = 0; r < img.height; ++r) {
        for (int col = 0; col < img.width; ++col) {
            const auto p = img.at(col, r);
            if (!(p[0] == 255 && p[1] == 255 && p[2] == 255)) ++covered;
        }
    }
    EXPECT_NEAR(covered, std::numbers::pi * 100.0, 0.05 * std::numbers::pi * 100.0);
}

TEST(SnapshotPicture, SpheresCuttingAnEdgeAppearOnBothSides) {
    const std::vector<double> pos{0.1, 1.0, 2.0};  // cuts x = 0
    const auto img = bc::render_spheres(pos, {1.0}, 1.0, {4.0, 4.0, 4.0}, 20);
    const auto left = img.at(1, 40), right = img.at(78, 40);
    EXPECT_FALSE(left[0] == 255 && left[1] == 255 && left[2] == 255);
    EXPECT_FALSE(right[0] == 255 && right[1] == 255 && right[2] == 255);
}

TEST(SnapshotPicture, DrawsThePictureOfAParticlesFile) {
    const fs::path dir = fs::temp_directory_path() / "bedwave_snapshot_picture_test";
    fs::remove_all(dir);
    fs::create_directories(dir);
    {
        bedwave::H5Out h((dir / "particles.h5").string());
        std::vector<double> pos, vel;
        for (int i = 0; i < 20; ++i) {
            pos.insert(pos.end(), {0.5 + (i % 4), 1.0 + (i % 3), 0.5 + i * 0.25});
            vel.insert(vel.end(), {0.0, 0.0, std::sin(i)});
        }
        h.write_2d("/frames/000000/position", pos, 20, 3);
        h.write_2d("/frames/000000/velocity", vel, 20, 3);
        h.set_attribute("/frames/000000", "time", 7.5);
        h.set_attribute("/", "box_x", 4.0);
        h.set_attribute("/", "box_y", 4.0);
        h.set_attribute("/", "box_z", 6.0);
    }
    const auto r = bc::draw_snapshot_picture(dir.string(), (dir / "figures").string());
    EXPECT_EQ(r.particles, 20u);
    EXPECT_DOUBLE_EQ(r.time, 7.5);
    EXPECT_DOUBLE_EQ(r.shift, 0.0);  // no results.h5: lab frame
    if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
        EXPECT_TRUE(r.drawn) << r.note;
        EXPECT_TRUE(fs::exists(dir / "figures" / "snapshot.svg"));
        EXPECT_TRUE(fs::exists(dir / "figures" / "snapshot.png"));
    }
    const auto none = bc::draw_snapshot_picture((dir / "missing").string(), dir.string());
    EXPECT_FALSE(none.drawn);
    EXPECT_NE(none.note.find("particles.h5"), std::string::npos);
}
