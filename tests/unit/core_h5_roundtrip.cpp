// HDF5 wrapper (core/h5.hpp): round trips of vectors, 2D arrays, scalars and attributes,
// overwrite semantics, and errors that name the path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <unistd.h>

#include "core/h5.hpp"

using bedwave::H5In;
using bedwave::H5Mode;
using bedwave::H5Out;

namespace {

class H5Test : public ::testing::Test {
  protected:
    void SetUp() override {
        // Unique per process: several build trees may run the suite at once on one machine.
        dir_ = std::filesystem::temp_directory_path() /
               ("bedwave_core_h5_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        std::filesystem::create_directories(dir_);
        path_ = (dir_ / "results.h5").string();
    }
    void TearDown() override { std::filesystem::remove_all(dir_); }

    // The message must name the path (and so tell the user which object is wrong).
    template <class F>
    void expect_error_naming(F&& f, const std::string& needle) {
        try {
            f();
            ADD_FAILURE() << "no error; expected one naming " << needle;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    }

    std::filesystem::path dir_;
    std::string path_;
};

}  // namespace

TEST_F(H5Test, VectorsScalarsAndUnits) {
    const std::vector<double> phi = {
        0.11, 0.2, 1.0 / 3.0, 0.63, -0.0, 5e-324, std::numeric_limits<double>::quiet_NaN()};
    const std::vector<int> counts = {1, -2, 3, 2147483647};
    const std::vector<std::int64_t> steps = {0, 9007199254740993, INT64_MIN};
    {
        H5Out out(path_);
        out.write("/dem/profiles/phi", phi, "1");
        out.write("/dem/profiles/counts", counts);
        out.write("/dem/timeseries/steps", steps);
        out.write("/dem/empty", std::vector<double>{});
        out.write_scalar("/dem/dt", 7.19e-5, "sqrt(d_p/g)");
        out.write_scalar("/dem/particles", 1651);
        out.flush();
    }
    const H5In in(path_);
    const auto back = in.read("/dem/profiles/phi");
    ASSERT_EQ(back.size(), phi.size());
    for (std::size_t i = 0; i + 1 < phi.size(); ++i) {
        EXPECT_EQ(back[i], phi[i]);
        EXPECT_EQ(std::signbit(back[i]), std::signbit(phi[i]));
    }
    EXPECT_TRUE(std::isnan(back.back()));  // HDF5 stores IEEE doubles: NaN survives
    EXPECT_EQ(in.read_attribute_string("/dem/profiles/phi", "units"), "1");
    const auto c = in.read_ints("/dem/profiles/counts");
    EXPECT_EQ(c, std::vector<std::int64_t>(counts.begin(), counts.end()));
    EXPECT_EQ(in.read_ints("/dem/timeseries/steps"), steps);
    EXPECT_TRUE(in.read("/dem/empty").empty());
    EXPECT_EQ(in.shape("/dem/empty"), std::vector<std::size_t>{0});
    EXPECT_EQ(in.read_scalar("/dem/dt"), 7.19e-5);
    EXPECT_TRUE(in.shape("/dem/dt").empty());
    EXPECT_EQ(in.read_attribute_string("/dem/dt", "units"), "sqrt(d_p/g)");
    EXPECT_EQ(in.read_ints("/dem/particles"), std::vector<std::int64_t>{1651});
    EXPECT_FALSE(in.has_attribute("/dem/profiles/counts", "units"));  // none given
    // Integers read as doubles convert; doubles are refused as integers (no silent truncation).
    EXPECT_EQ(in.read("/dem/profiles/counts")[1], -2.0);
    EXPECT_THROW(in.read_ints("/dem/profiles/phi"), std::runtime_error);
}

TEST_F(H5Test, TwoDimensionalRowMajor) {
    const std::size_t rows = 3, cols = 4;
    std::vector<double> a(rows * cols);
    for (std::size_t r = 0; r < rows; ++r) {
        for (std::size_t c = 0; c < cols; ++c)
            a[r * cols + c] = 10.0 * static_cast<double>(r) + static_cast<double>(c);
    }
    {
        H5Out out(path_);
        out.write_2d("/dem/profiles/snapshots", a, rows, cols, "1");
        expect_error_naming([&] { out.write_2d("/bad", a, 5, 5); }, "/bad");
    }
    const H5In in(path_);
    EXPECT_EQ(in.shape("/dem/profiles/snapshots"), (std::vector<std::size_t>{3, 4}));
    const auto m = in.read_2d("/dem/profiles/snapshots");
    ASSERT_EQ(m.rows, rows);
    ASSERT_EQ(m.cols, cols);
    EXPECT_EQ(m(2, 1), 21.0);  // row-major: element (r, c) at r*cols + c
    EXPECT_EQ(m(1, 3), 13.0);
    EXPECT_EQ(m.data, a);
    // A 2D dataset is not a vector, and a vector is not 2D.
    expect_error_naming([&] { in.read("/dem/profiles/snapshots"); }, "/dem/profiles/snapshots");
    EXPECT_FALSE(in.exists("/bad"));
}

TEST_F(H5Test, AttributesOnGroupsDatasetsAndRoot) {
    const std::string scene =
        "[scene]\nname = \"t\"\n# \xc3\xa9 UTF-8\n" + std::string(100000, '#');
    {
        H5Out out(path_);
        out.set_attribute("/", "scene", scene);  // > 64 KiB: needs variable-length storage
        out.set_attribute("/", "version", "0.1.0");
        out.set_attribute("/tfm", "integrator", "ida");  // group created on demand
        out.set_attribute("/tfm", "rtol", 1e-6);
        out.set_attribute("/tfm", "cells", 256);
        out.write("/tfm/phi", std::vector<double>{0.5, 0.4});
        out.set_attribute("/tfm/phi", "units", "1");
        out.set_attribute("/tfm/phi", "units", "volume fraction");  // replaced, not duplicated
        expect_error_naming([&] { out.set_attribute("/tfm/phi/x", "a", 1.0); }, "/tfm/phi/x");
    }
    const H5In in(path_);
    EXPECT_EQ(in.read_attribute_string("/", "scene"), scene);
    EXPECT_EQ(in.read_attribute_string("/", "version"), "0.1.0");
    EXPECT_EQ(in.read_attribute_string("/tfm", "integrator"), "ida");
    EXPECT_EQ(in.read_attribute_double("/tfm", "rtol"), 1e-6);
    EXPECT_EQ(in.read_attribute_int("/tfm", "cells"), 256);
    EXPECT_EQ(in.read_attribute_double("/tfm", "cells"), 256.0);
    EXPECT_EQ(in.read_attribute_string("/tfm/phi", "units"), "volume fraction");
    EXPECT_TRUE(in.has_attribute("/tfm", "rtol"));
    EXPECT_FALSE(in.has_attribute("/tfm", "atol"));
    EXPECT_FALSE(in.has_attribute("/nothing/here", "atol"));
    expect_error_naming([&] { in.read_attribute_string("/tfm", "rtol"); }, "rtol");
    expect_error_naming([&] { in.read_attribute_double("/tfm", "integrator"); }, "integrator");
    expect_error_naming([&] { in.read_attribute_double("/tfm", "atol"); }, "atol");
    expect_error_naming([&] { in.read_attribute_double("/nothing", "atol"); }, "/nothing");
}

TEST_F(H5Test, OverwriteReplacesDatasetAndReadWriteKeepsOthers) {
    {
        H5Out out(path_);
        out.write("/dem/profiles/phi", std::vector<double>(10, 0.4), "1");
        out.write("/dem/profiles/phi", std::vector<double>{0.1, 0.2, 0.3});  // other shape
        out.write("/dem/profiles/z", std::vector<double>{0.0, 1.5, 3.0}, "d_p");
    }
    {
        H5In in(path_);
        EXPECT_EQ(in.read("/dem/profiles/phi"), (std::vector<double>{0.1, 0.2, 0.3}));
        // The replaced dataset got no units this time: the old attribute went with it.
        EXPECT_FALSE(in.has_attribute("/dem/profiles/phi", "units"));
    }
    {
        // A later stage (tfm) adds to the file and replaces one dataset; the rest survives.
        H5Out out(path_, H5Mode::ReadWrite);
        out.write("/tfm/phi", std::vector<double>{0.44});
        out.write_2d("/dem/profiles/phi", std::vector<double>{1, 2, 3, 4}, 2, 2);
        expect_error_naming([&] { out.write("/dem/profiles", std::vector<double>{1.0}); },
                            "/dem/profiles");  // a group is never replaced by a dataset
        expect_error_naming([&] { out.write("/dem/profiles/z/x", std::vector<double>{1.0}); },
                            "/dem/profiles/z");  // a dataset is not a group
    }
    {
        H5In in(path_);
        EXPECT_EQ(in.read("/dem/profiles/z"), (std::vector<double>{0.0, 1.5, 3.0}));
        EXPECT_EQ(in.read_attribute_string("/dem/profiles/z", "units"), "d_p");
        EXPECT_EQ(in.read_2d("/dem/profiles/phi").data, (std::vector<double>{1, 2, 3, 4}));
        EXPECT_EQ(in.read_scalar("/tfm/phi"), 0.44);
    }
    {
        // Truncate starts afresh.
        H5Out out(path_, H5Mode::Truncate);
        out.write("/x", std::vector<double>{1.0});
    }
    H5In in(path_);
    EXPECT_FALSE(in.exists("/dem"));
    EXPECT_TRUE(in.exists("/x"));
}

TEST_F(H5Test, ExistsListAndMissingPaths) {
    {
        H5Out out(path_);
        out.write("/dem/profiles/phi", std::vector<double>{1.0});
        out.write("/dem/profiles/z", std::vector<double>{1.0});
        out.create_group("/dem/timeseries");
        out.create_group("/compare/branches/compaction");
    }
    const H5In in(path_);
    EXPECT_TRUE(in.exists("/"));
    EXPECT_TRUE(in.exists("/dem/profiles/phi"));
    EXPECT_TRUE(in.exists("/dem/profiles/"));  // trailing slash tolerated
    EXPECT_FALSE(in.exists("/dem/profiles/T"));
    EXPECT_FALSE(in.exists("/no/such/parent"));  // missing parent: false, not an error
    EXPECT_TRUE(in.is_group("/compare/branches/compaction"));
    EXPECT_TRUE(in.is_dataset("/dem/profiles/z"));
    EXPECT_FALSE(in.is_dataset("/dem/profiles"));
    EXPECT_EQ(in.list("/dem"), (std::vector<std::string>{"profiles", "timeseries"}));
    EXPECT_EQ(in.list("/dem/profiles"), (std::vector<std::string>{"phi", "z"}));
    EXPECT_EQ(in.list("/"), (std::vector<std::string>{"compare", "dem"}));
    expect_error_naming([&] { in.read("/dem/profiles/T"); }, "/dem/profiles/T");
    expect_error_naming([&] { in.read("/dem/profiles"); }, "/dem/profiles");
    expect_error_naming([&] { in.list("/dem/profiles/phi"); }, "/dem/profiles/phi");
    expect_error_naming([&] { in.read_2d("/dem/profiles/phi"); }, "/dem/profiles/phi");
    expect_error_naming([&] { in.read("dem/profiles/phi"); }, "dem/profiles/phi");  // relative
    expect_error_naming([&] { in.read("/dem//phi"); }, "/dem//phi");
}

TEST_F(H5Test, FileErrorsNameTheFile) {
    expect_error_naming([&] { H5In in((dir_ / "missing.h5").string()); }, "missing.h5");
    expect_error_naming([&] { H5Out out((dir_ / "no_dir" / "x.h5").string()); }, "x.h5");
    // Not an HDF5 file.
    const std::string txt = (dir_ / "text.h5").string();
    {
        std::FILE* f = std::fopen(txt.c_str(), "w");
        ASSERT_NE(f, nullptr);
        std::fputs("not hdf5\n", f);
        std::fclose(f);
    }
    expect_error_naming([&] { H5In in(txt); }, "text.h5");
    expect_error_naming([&] { H5Out out(txt, H5Mode::ReadWrite); }, "text.h5");
    H5Out closed;
    EXPECT_FALSE(closed.is_open());
    expect_error_naming([&] { closed.write("/a", std::vector<double>{1.0}); }, "/a");
}
