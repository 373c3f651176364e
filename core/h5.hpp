// A thin RAII layer over the HDF5 C++ API (H5Cpp.h) for results.h5 (SPEC section 6):
// datasets addressed by absolute paths like "/dem/profiles/phi", parent groups created on
// demand, a "units" string attribute per dataset, string/number attributes on groups and
// datasets. The effective scene is stored by the caller as the string attribute "scene" on "/".
//
// Every failure is a std::runtime_error whose message names the file and the object path
// (HDF5's own exceptions are not std::exceptions and its error stack printing is turned off).
// Strings are stored as variable-length UTF-8 (h5py reads them as str), so a long scene text
// does not hit the 64 KiB limit of fixed-size attributes.
//
// Not thread-safe: the Debian HDF5 is not built thread-safe; write from one thread.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace bedwave {

namespace h5_detail {
struct FileHandle;  // owns the H5::H5File (keeps H5Cpp.h out of every includer)
}

enum class H5Mode {
    Truncate,   // create, replacing an existing file
    ReadWrite,  // open an existing file to add or replace objects; create it if absent
};

class H5Out {
  public:
    H5Out();
    explicit H5Out(const std::string& path, H5Mode mode = H5Mode::Truncate);
    ~H5Out();  // closes (flushes) the file
    H5Out(H5Out&&) noexcept;
    H5Out& operator=(H5Out&&) noexcept;
    H5Out(const H5Out&) = delete;
    H5Out& operator=(const H5Out&) = delete;

    void open(const std::string& path, H5Mode mode = H5Mode::Truncate);
    bool is_open() const;
    void close();
    const std::string& filename() const { return filename_; }

    // 1D datasets. An existing dataset at `path` is replaced (whatever its shape or type); a
    // group there is an error. Non-empty `units` is stored as the "units" attribute.
    void write(const std::string& path, const std::vector<double>& data,
               std::string_view units = {});
    void write(const std::string& path, const std::vector<int>& data, std::string_view units = {});
    void write(const std::string& path, const std::vector<std::int64_t>& data,
               std::string_view units = {});
    // 2D dataset rows x cols from row-major data (data.size() must equal rows*cols).
    void write_2d(const std::string& path, const std::vector<double>& data, std::size_t rows,
                  std::size_t cols, std::string_view units = {});
    // Scalar datasets (rank 0).
    void write_scalar(const std::string& path, double x, std::string_view units = {});
    template <std::integral I>
    requires(!std::same_as<I, bool>) void write_scalar(const std::string& path, I x,
                                                       std::string_view units = {}) {
        write_int_scalar(path, static_cast<std::int64_t>(x), units);
    }

    // Attributes on an existing group or dataset (path "/" is the file's root group; other
    // groups are created if missing). An existing attribute of that name is replaced.
    void set_attribute(const std::string& path, const std::string& name, std::string_view value);
    void set_attribute(const std::string& path, const std::string& name, double value);
    template <std::integral I>
    requires(!std::same_as<I, bool>) void set_attribute(const std::string& path,
                                                        const std::string& name, I value) {
        set_int_attribute(path, name, static_cast<std::int64_t>(value));
    }

    // Creates the group (and its parents) if missing.
    void create_group(const std::string& path);

    void flush();

  private:
    void write_int_scalar(const std::string& path, std::int64_t x, std::string_view units);
    void set_int_attribute(const std::string& path, const std::string& name, std::int64_t v);
    h5_detail::FileHandle& file(const std::string& what);
    std::unique_ptr<h5_detail::FileHandle> f_;
    std::string filename_;
};

// Row-major 2D array read back from a dataset.
struct H5Matrix {
    std::size_t rows = 0, cols = 0;
    std::vector<double> data;  // row-major, rows*cols
    double operator()(std::size_t r, std::size_t c) const { return data[r * cols + c]; }
};

class H5In {
  public:
    explicit H5In(const std::string& path);  // read-only
    ~H5In();
    H5In(H5In&&) noexcept;
    H5In& operator=(H5In&&) noexcept;
    H5In(const H5In&) = delete;
    H5In& operator=(const H5In&) = delete;

    // True if a group or dataset exists at path (every prefix checked, so a missing parent is
    // simply false). "/" always exists.
    bool exists(const std::string& path) const;
    bool is_group(const std::string& path) const;
    bool is_dataset(const std::string& path) const;
    // Names of the members of a group (not full paths), in HDF5's name order.
    std::vector<std::string> list(const std::string& group) const;
    // Dimensions of a dataset ({} for a scalar).
    std::vector<std::size_t> shape(const std::string& path) const;

    // A rank-0 or rank-1 dataset, converted to double (integers convert too).
    std::vector<double> read(const std::string& path) const;
    std::vector<std::int64_t> read_ints(const std::string& path) const;
    H5Matrix read_2d(const std::string& path) const;
    double read_scalar(const std::string& path) const;  // rank 0 or exactly one element

    bool has_attribute(const std::string& path, const std::string& name) const;
    std::string read_attribute_string(const std::string& path, const std::string& name) const;
    double read_attribute_double(const std::string& path, const std::string& name) const;
    std::int64_t read_attribute_int(const std::string& path, const std::string& name) const;

    const std::string& filename() const { return filename_; }

  private:
    std::unique_ptr<h5_detail::FileHandle> f_;
    std::string filename_;
};

}  // namespace bedwave
