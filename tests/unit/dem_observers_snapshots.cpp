// Particle snapshot writer: HDF5 frames read back, contact counts, XDMF index, resume.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "core/h5.hpp"
#include "dem/snapshots.hpp"
#include "dem_observers_synthetic.hpp"
#include "tests/unit/test_files.hpp"

using namespace bedwave::dem;

namespace {
std::size_t occurrences(const std::string& s, const std::string& what) {
    std::size_t n = 0;
    for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
    return n;
}
}  // namespace

TEST(ParticleSnapshots, FramesRoundTripWithContactsAndXdmfIndex) {
    const auto dir =
        std::filesystem::temp_directory_path() / ("bedwave_snap_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::string stem = (dir / "particles").string();
    // Three particles in a row along x, touching neighbours 0-1 and 1-2.
    BoxGeometry box;
    box.L = {6, 6, 6};
    ParticleState s;
    s.resize(3);
    s.x = {1.0, 1.99, 2.98};
    s.y = {3, 3, 3};
    s.z = {3, 3, 3};
    s.vz = {0.1, 0.2, 0.3};
    s.wx = {1, 2, 3};
    {
        ParticleSnapshotWriter w(stem);
        w.write(0.5, s, box, nullptr);  // contacts from its own neighbour search
        std::vector<PairForce> pairs = {{0, 1, {-0.99, 0, 0}, {-1, 0, 0}, true},
                                        {1, 2, {-0.99, 0, 0}, {-1, 0, 0}, false}};
        w.write(1.0, s, box, &pairs);  // contacts from the pair list (only touching ones)
        EXPECT_EQ(w.frames(), 2u);
        // A second file checkpointed after one frame, then resumed: frame 0 is kept and the
        // resumed run appends frame 1.
        ParticleSnapshotWriter r(stem + "_copy");
        r.write(0.0, s, box, nullptr);
        const auto b2 = r.save_state();
        ParticleSnapshotWriter resumed(stem + "_copy", true);
        resumed.restore_state(b2);
        resumed.write(2.0, s, box, nullptr);
        EXPECT_EQ(resumed.frames(), 2u);
    }
    bedwave::H5In in(stem + ".h5");
    const auto pos = in.read_2d("/frames/000000/position");
    ASSERT_EQ(pos.rows, 3u);
    ASSERT_EQ(pos.cols, 3u);
    EXPECT_DOUBLE_EQ(pos(1, 0), 1.99);
    EXPECT_DOUBLE_EQ(in.read_2d("/frames/000001/velocity")(2, 2), 0.3);
    EXPECT_DOUBLE_EQ(in.read_2d("/frames/000001/angular_velocity")(1, 0), 2.0);
    EXPECT_EQ(in.read_ints("/frames/000000/contacts"), (std::vector<std::int64_t>{1, 2, 1}));
    EXPECT_EQ(in.read_ints("/frames/000001/contacts"), (std::vector<std::int64_t>{1, 1, 0}));
    EXPECT_DOUBLE_EQ(in.read_attribute_double("/frames/000001", "time"), 1.0);
    const auto x = test::read_text(stem + ".xdmf");
    EXPECT_EQ(occurrences(x, "<Time Value="), 2u);
    EXPECT_NE(x.find("particles.h5:/frames/000001/position"), std::string::npos);
    EXPECT_NE(x.find("TopologyType=\"Polyvertex\" NumberOfElements=\"3\""), std::string::npos);
    const auto xc = test::read_text(stem + "_copy.xdmf");
    EXPECT_EQ(occurrences(xc, "<Time Value="), 2u);
    EXPECT_NE(xc.find("<Time Value=\"2\"/>"), std::string::npos);
    bedwave::H5In inc(stem + "_copy.h5");
    EXPECT_TRUE(inc.exists("/frames/000000/position"));  // kept across the resume
    std::filesystem::remove_all(dir);
}
