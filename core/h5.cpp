#include "core/h5.hpp"

#include <H5Cpp.h>

#include <filesystem>
#include <stdexcept>
#include <utility>

namespace bedwave {

namespace h5_detail {
struct FileHandle {
    H5::H5File file;
};
}  // namespace h5_detail

namespace {

using h5_detail::FileHandle;

// Split "/a/b/c" into {"a","b","c"}; "/" gives {}. Refuses relative paths and empty or "."
// components, which HDF5 would otherwise interpret in surprising ways.
std::vector<std::string> split_path(const std::string& path) {
    if (path.empty() || path[0] != '/') {
        throw std::runtime_error("h5: path '" + path + "' must be absolute (start with '/')");
    }
    std::vector<std::string> parts;
    std::size_t i = 1;
    while (i <= path.size()) {
        const std::size_t j = path.find('/', i);
        const std::size_t end = j == std::string::npos ? path.size() : j;
        std::string part = path.substr(i, end - i);
        if (part.empty() || part == "." || part == "..") {
            if (end == path.size() && part.empty()) break;  // trailing '/' (or just "/")
            throw std::runtime_error("h5: path '" + path + "' has an empty or relative component");
        }
        parts.push_back(std::move(part));
        i = end + 1;
    }
    return parts;
}

std::string join(const std::vector<std::string>& parts, std::size_t n) {
    if (n == 0) return "/";
    std::string s;
    for (std::size_t k = 0; k < n; ++k) s += "/" + parts[k];
    return s;
}

// Runs f, turning HDF5's exceptions (not std::exceptions) into std::runtime_error naming the
// file, the operation and the object path.
template <class F>
auto guarded(const std::string& file, const std::string& what, const std::string& path, F&& f)
    -> decltype(f()) {
    try {
        return f();
    } catch (const H5::Exception& e) {
        throw std::runtime_error("h5: " + file + ": " + what + " '" + path +
                                 "' failed: " + e.getFuncName() + ": " + e.getDetailMsg());
    }
}

// Link exists at every prefix of path (H5Lexists fails on a missing intermediate group).
bool link_exists(const H5::H5File& f, const std::vector<std::string>& parts) {
    for (std::size_t n = 1; n <= parts.size(); ++n) {
        const std::string p = join(parts, n);
        const htri_t r = H5Lexists(f.getId(), p.c_str(), H5P_DEFAULT);
        if (r <= 0) return false;
    }
    return true;
}

H5O_type_t object_type(const H5::H5File& f, const std::vector<std::string>& parts) {
    if (parts.empty()) return H5O_TYPE_GROUP;
    return f.childObjType(join(parts, parts.size()));
}

void ensure_groups(H5::H5File& f, const std::vector<std::string>& parts, std::size_t n,
                   const std::string& filename, const std::string& full) {
    for (std::size_t k = 1; k <= n; ++k) {
        const std::vector<std::string> prefix(parts.begin(),
                                              parts.begin() + static_cast<std::ptrdiff_t>(k));
        const std::string p = join(parts, k);
        if (link_exists(f, prefix)) {
            if (object_type(f, prefix) != H5O_TYPE_GROUP) {
                throw std::runtime_error("h5: " + filename + ": cannot create '" + full + "': '" +
                                         p + "' is not a group");
            }
        } else {
            f.createGroup(p);
        }
    }
}

// A group or dataset opened as the H5Object that carries attributes. (H5Object's destructor
// is protected, so the concrete object is held by value.)
class AttributeHolder {
  public:
    AttributeHolder(H5::H5File& f, const std::vector<std::string>& parts) {
        const std::string p = join(parts, parts.size());
        if (object_type(f, parts) == H5O_TYPE_DATASET) {
            dataset_ = f.openDataSet(p);
            is_dataset_ = true;
        } else {
            group_ = f.openGroup(p);
        }
    }
    H5::H5Object& operator*() {
        if (is_dataset_) return dataset_;
        return group_;
    }
    H5::H5Object* operator->() { return &**this; }

  private:
    H5::Group group_;
    H5::DataSet dataset_;
    bool is_dataset_ = false;
};

AttributeHolder open_object(H5::H5File& f, const std::vector<std::string>& parts) {
    return AttributeHolder(f, parts);
}

H5::StrType utf8_string_type() {
    H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
    t.setCset(H5T_CSET_UTF8);
    return t;
}

void put_string_attribute(H5::H5Object& obj, const std::string& name, std::string_view value) {
    if (obj.attrExists(name)) obj.removeAttr(name);
    const H5::StrType t = utf8_string_type();
    H5::Attribute a = obj.createAttribute(name, t, H5::DataSpace(H5S_SCALAR));
    a.write(t, std::string(value));
}

void write_dataset(H5::H5File& f, const std::string& filename, const std::string& path,
                   const H5::PredType& file_type, const H5::PredType& mem_type, const void* data,
                   const std::vector<hsize_t>& dims, std::string_view units) {
    const auto parts = split_path(path);
    if (parts.empty()) throw std::runtime_error("h5: " + filename + ": '/' is not a dataset path");
    guarded(filename, "write", path, [&] {
        ensure_groups(f, parts, parts.size() - 1, filename, path);
        if (link_exists(f, parts)) {
            if (object_type(f, parts) != H5O_TYPE_DATASET) {
                throw std::runtime_error("h5: " + filename + ": cannot write dataset '" + path +
                                         "': a group exists there");
            }
            // Replace rather than rewrite in place: the new data may have another shape.
            f.unlink(path);
        }
        const H5::DataSpace space = dims.empty()
                                        ? H5::DataSpace(H5S_SCALAR)
                                        : H5::DataSpace(static_cast<int>(dims.size()), dims.data());
        H5::DataSet ds = f.createDataSet(path, file_type, space);
        hsize_t count = 1;
        for (hsize_t d : dims) count *= d;
        if (count > 0) ds.write(data, mem_type);
        if (!units.empty()) put_string_attribute(ds, "units", units);
    });
}

H5::DataSet open_dataset(const H5::H5File& f, const std::string& filename,
                         const std::string& path) {
    const auto parts = split_path(path);
    if (parts.empty() || !link_exists(f, parts)) {
        throw std::runtime_error("h5: " + filename + ": no dataset '" + path + "'");
    }
    if (object_type(f, parts) != H5O_TYPE_DATASET) {
        throw std::runtime_error("h5: " + filename + ": '" + path + "' is not a dataset");
    }
    return f.openDataSet(path);
}

std::vector<hsize_t> dataset_dims(const H5::DataSet& ds) {
    const H5::DataSpace sp = ds.getSpace();
    const int rank = sp.getSimpleExtentNdims();
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (rank > 0) sp.getSimpleExtentDims(dims.data());
    return dims;
}

std::size_t element_count(const std::vector<hsize_t>& dims) {
    std::size_t n = 1;
    for (hsize_t d : dims) n *= static_cast<std::size_t>(d);
    return n;
}

void require_numeric(const H5::DataSet& ds, const std::string& filename, const std::string& path,
                     bool integer_only) {
    const H5T_class_t c = ds.getTypeClass();
    const bool ok = c == H5T_INTEGER || (!integer_only && c == H5T_FLOAT);
    if (!ok) {
        throw std::runtime_error("h5: " + filename + ": dataset '" + path + "' is not " +
                                 (integer_only ? "an integer" : "a numeric") + " dataset");
    }
}

template <class T>
std::vector<T> read_flat(const H5::H5File& f, const std::string& filename, const std::string& path,
                         const H5::PredType& mem, bool integer_only, int max_rank) {
    return guarded(filename, "read", path, [&] {
        const H5::DataSet ds = open_dataset(f, filename, path);
        require_numeric(ds, filename, path, integer_only);
        const auto dims = dataset_dims(ds);
        if (static_cast<int>(dims.size()) > max_rank) {
            throw std::runtime_error("h5: " + filename + ": dataset '" + path + "' has rank " +
                                     std::to_string(dims.size()) + ", expected at most " +
                                     std::to_string(max_rank));
        }
        std::vector<T> out(element_count(dims));
        if (!out.empty()) ds.read(out.data(), mem);
        return out;
    });
}

std::unique_ptr<FileHandle> open_file(const std::string& path, unsigned flags) {
    H5::Exception::dontPrint();
    return guarded(path, "open", "/", [&] {
        auto h = std::make_unique<FileHandle>();
        h->file = H5::H5File(path, flags);
        return h;
    });
}

}  // namespace

// ---- H5Out ---------------------------------------------------------------------------------

H5Out::H5Out() = default;
H5Out::H5Out(const std::string& path, H5Mode mode) {
    open(path, mode);
}
H5Out::~H5Out() {
    try {
        close();
    } catch (...) {
        // A destructor must not throw; call close() explicitly to see the error.
    }
}
H5Out::H5Out(H5Out&&) noexcept = default;
H5Out& H5Out::operator=(H5Out&&) noexcept = default;

void H5Out::open(const std::string& path, H5Mode mode) {
    close();
    const bool append = mode == H5Mode::ReadWrite && std::filesystem::exists(path);
    f_ = open_file(path, append ? H5F_ACC_RDWR : H5F_ACC_TRUNC);
    filename_ = path;
}

bool H5Out::is_open() const {
    return f_ != nullptr;
}

void H5Out::close() {
    if (!f_) return;
    auto f = std::move(f_);
    guarded(filename_, "close", "/", [&] { f->file.close(); });
}

h5_detail::FileHandle& H5Out::file(const std::string& what) {
    if (!f_) throw std::runtime_error("h5: " + what + ": no file open");
    return *f_;
}

void H5Out::write(const std::string& path, const std::vector<double>& data,
                  std::string_view units) {
    write_dataset(file(path).file, filename_, path, H5::PredType::IEEE_F64LE,
                  H5::PredType::NATIVE_DOUBLE, data.data(), {data.size()}, units);
}

void H5Out::write(const std::string& path, const std::vector<int>& data, std::string_view units) {
    write_dataset(file(path).file, filename_, path, H5::PredType::STD_I32LE,
                  H5::PredType::NATIVE_INT, data.data(), {data.size()}, units);
}

void H5Out::write(const std::string& path, const std::vector<std::int64_t>& data,
                  std::string_view units) {
    write_dataset(file(path).file, filename_, path, H5::PredType::STD_I64LE,
                  H5::PredType::NATIVE_INT64, data.data(), {data.size()}, units);
}

void H5Out::write_2d(const std::string& path, const std::vector<double>& data, std::size_t rows,
                     std::size_t cols, std::string_view units) {
    if (data.size() != rows * cols) {
        throw std::runtime_error("h5: " + filename_ + ": write '" + path +
                                 "': " + std::to_string(data.size()) + " values for " +
                                 std::to_string(rows) + " x " + std::to_string(cols));
    }
    write_dataset(file(path).file, filename_, path, H5::PredType::IEEE_F64LE,
                  H5::PredType::NATIVE_DOUBLE, data.data(), {rows, cols}, units);
}

void H5Out::write_scalar(const std::string& path, double x, std::string_view units) {
    write_dataset(file(path).file, filename_, path, H5::PredType::IEEE_F64LE,
                  H5::PredType::NATIVE_DOUBLE, &x, {}, units);
}

void H5Out::write_int_scalar(const std::string& path, std::int64_t x, std::string_view units) {
    write_dataset(file(path).file, filename_, path, H5::PredType::STD_I64LE,
                  H5::PredType::NATIVE_INT64, &x, {}, units);
}

void H5Out::create_group(const std::string& path) {
    H5::H5File& f = file(path).file;
    const auto parts = split_path(path);
    guarded(filename_, "create group", path,
            [&] { ensure_groups(f, parts, parts.size(), filename_, path); });
}

namespace {
// The object at path for an attribute: groups are created on demand, a missing dataset is an
// error (a dataset cannot be created without data).
AttributeHolder attribute_target(H5::H5File& f, const std::string& filename,
                                 const std::string& path) {
    const auto parts = split_path(path);
    if (!link_exists(f, parts)) ensure_groups(f, parts, parts.size(), filename, path);
    return open_object(f, parts);
}
}  // namespace

void H5Out::set_attribute(const std::string& path, const std::string& name,
                          std::string_view value) {
    H5::H5File& f = file(path).file;
    guarded(filename_, "set attribute '" + name + "' on", path, [&] {
        auto obj = attribute_target(f, filename_, path);
        put_string_attribute(*obj, name, value);
    });
}

void H5Out::set_attribute(const std::string& path, const std::string& name, double value) {
    H5::H5File& f = file(path).file;
    guarded(filename_, "set attribute '" + name + "' on", path, [&] {
        auto obj = attribute_target(f, filename_, path);
        if (obj->attrExists(name)) obj->removeAttr(name);
        H5::Attribute a =
            obj->createAttribute(name, H5::PredType::IEEE_F64LE, H5::DataSpace(H5S_SCALAR));
        a.write(H5::PredType::NATIVE_DOUBLE, &value);
    });
}

void H5Out::set_int_attribute(const std::string& path, const std::string& name, std::int64_t v) {
    H5::H5File& f = file(path).file;
    guarded(filename_, "set attribute '" + name + "' on", path, [&] {
        auto obj = attribute_target(f, filename_, path);
        if (obj->attrExists(name)) obj->removeAttr(name);
        H5::Attribute a =
            obj->createAttribute(name, H5::PredType::STD_I64LE, H5::DataSpace(H5S_SCALAR));
        a.write(H5::PredType::NATIVE_INT64, &v);
    });
}

void H5Out::flush() {
    H5::H5File& f = file("flush").file;
    guarded(filename_, "flush", "/", [&] { f.flush(H5F_SCOPE_GLOBAL); });
}

// ---- H5In ----------------------------------------------------------------------------------

H5In::H5In(const std::string& path) : f_(open_file(path, H5F_ACC_RDONLY)), filename_(path) {}
H5In::~H5In() = default;
H5In::H5In(H5In&&) noexcept = default;
H5In& H5In::operator=(H5In&&) noexcept = default;

bool H5In::exists(const std::string& path) const {
    const auto parts = split_path(path);
    return guarded(filename_, "look up", path, [&] { return link_exists(f_->file, parts); });
}

bool H5In::is_group(const std::string& path) const {
    const auto parts = split_path(path);
    return guarded(filename_, "look up", path, [&] {
        return link_exists(f_->file, parts) && object_type(f_->file, parts) == H5O_TYPE_GROUP;
    });
}

bool H5In::is_dataset(const std::string& path) const {
    const auto parts = split_path(path);
    return guarded(filename_, "look up", path, [&] {
        return link_exists(f_->file, parts) && object_type(f_->file, parts) == H5O_TYPE_DATASET;
    });
}

std::vector<std::string> H5In::list(const std::string& group) const {
    if (!is_group(group))
        throw std::runtime_error("h5: " + filename_ + ": no group '" + group + "'");
    return guarded(filename_, "list", group, [&] {
        const H5::Group g = f_->file.openGroup(join(split_path(group), split_path(group).size()));
        std::vector<std::string> names;
        const hsize_t n = g.getNumObjs();
        names.reserve(static_cast<std::size_t>(n));
        for (hsize_t i = 0; i < n; ++i) names.push_back(g.getObjnameByIdx(i));
        return names;
    });
}

std::vector<std::size_t> H5In::shape(const std::string& path) const {
    return guarded(filename_, "read shape of", path, [&] {
        const auto dims = dataset_dims(open_dataset(f_->file, filename_, path));
        return std::vector<std::size_t>(dims.begin(), dims.end());
    });
}

std::vector<double> H5In::read(const std::string& path) const {
    return read_flat<double>(f_->file, filename_, path, H5::PredType::NATIVE_DOUBLE, false, 1);
}

std::vector<std::int64_t> H5In::read_ints(const std::string& path) const {
    return read_flat<std::int64_t>(f_->file, filename_, path, H5::PredType::NATIVE_INT64, true, 1);
}

H5Matrix H5In::read_2d(const std::string& path) const {
    const auto dims = shape(path);
    if (dims.size() != 2) {
        throw std::runtime_error("h5: " + filename_ + ": dataset '" + path + "' has rank " +
                                 std::to_string(dims.size()) + ", expected 2");
    }
    H5Matrix m;
    m.rows = dims[0];
    m.cols = dims[1];
    m.data = read_flat<double>(f_->file, filename_, path, H5::PredType::NATIVE_DOUBLE, false, 2);
    return m;
}

double H5In::read_scalar(const std::string& path) const {
    const auto v =
        read_flat<double>(f_->file, filename_, path, H5::PredType::NATIVE_DOUBLE, false, 1);
    if (v.size() != 1) {
        throw std::runtime_error("h5: " + filename_ + ": dataset '" + path + "' has " +
                                 std::to_string(v.size()) + " elements, expected a scalar");
    }
    return v[0];
}

namespace {
H5::Attribute open_attribute(H5::H5File& f, const std::string& filename, const std::string& path,
                             const std::string& name) {
    const auto parts = split_path(path);
    if (!link_exists(f, parts)) {
        throw std::runtime_error("h5: " + filename + ": no object '" + path + "' (attribute '" +
                                 name + "')");
    }
    auto obj = open_object(f, parts);
    if (!obj->attrExists(name)) {
        throw std::runtime_error("h5: " + filename + ": '" + path + "' has no attribute '" + name +
                                 "'");
    }
    return obj->openAttribute(name);
}

template <class T>
T read_numeric_attribute(H5::H5File& f, const std::string& filename, const std::string& path,
                         const std::string& name, const H5::PredType& mem, bool integer_only) {
    return guarded(filename, "read attribute '" + name + "' of", path, [&] {
        const H5::Attribute a = open_attribute(f, filename, path, name);
        const H5T_class_t c = a.getTypeClass();
        if (!(c == H5T_INTEGER || (!integer_only && c == H5T_FLOAT)) ||
            a.getSpace().getSimpleExtentNpoints() != 1) {
            throw std::runtime_error("h5: " + filename + ": attribute '" + name + "' of '" + path +
                                     "' is not a " + (integer_only ? "integer" : "number"));
        }
        T x{};
        a.read(mem, &x);
        return x;
    });
}
}  // namespace

bool H5In::has_attribute(const std::string& path, const std::string& name) const {
    const auto parts = split_path(path);
    return guarded(filename_, "look up attribute '" + name + "' of", path, [&] {
        if (!link_exists(f_->file, parts)) return false;
        return open_object(f_->file, parts)->attrExists(name);
    });
}

std::string H5In::read_attribute_string(const std::string& path, const std::string& name) const {
    return guarded(filename_, "read attribute '" + name + "' of", path, [&] {
        const H5::Attribute a = open_attribute(f_->file, filename_, path, name);
        if (a.getTypeClass() != H5T_STRING) {
            throw std::runtime_error("h5: " + filename_ + ": attribute '" + name + "' of '" + path +
                                     "' is not a string");
        }
        std::string s;
        // Handles both variable-length and fixed-length string attributes.
        a.read(a.getStrType(), s);
        return s;
    });
}

double H5In::read_attribute_double(const std::string& path, const std::string& name) const {
    return read_numeric_attribute<double>(f_->file, filename_, path, name,
                                          H5::PredType::NATIVE_DOUBLE, false);
}

std::int64_t H5In::read_attribute_int(const std::string& path, const std::string& name) const {
    return read_numeric_attribute<std::int64_t>(f_->file, filename_, path, name,
                                                H5::PredType::NATIVE_INT64, true);
}

}  // namespace bedwave
