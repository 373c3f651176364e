// Particle snapshot writer: HDF5 frames plus an XDMF index (see snapshots.hpp).
#include "dem/snapshots.hpp"

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/errors.hpp"
#include "core/h5.hpp"
#include "dem/observers_bytes.hpp"
#include "dem/rdf.hpp"

namespace bedwave::dem {

namespace {

std::string frame_group(std::size_t f) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "/frames/%06zu", f);
    return buf;
}

std::string basename_of(const std::string& path) {
    const auto p = path.find_last_of('/');
    return p == std::string::npos ? path : path.substr(p + 1);
}

constexpr std::uint32_t writer_magic = 0x42535031;  // "BSP1"

}  // namespace

std::vector<int> contact_counts(const ParticleState& s, const BoxGeometry& box,
                                const std::vector<PairForce>* pairs) {
    std::vector<int> c(s.size(), 0);
    if (pairs != nullptr) {
        for (const PairForce& p : *pairs)
            if (p.touching) {
                ++c[p.i];
                ++c[p.j];
            }
    } else {
        // Every ordered pair is visited once from each side: count only i's side.
        for_each_neighbour(s, box, 1.0,
                           [&](std::uint32_t i, std::uint32_t, double, double, double) { ++c[i]; });
    }
    return c;
}

ParticleSnapshotWriter::ParticleSnapshotWriter(std::string stem, bool resume)
    : stem_(std::move(stem)),
      h5_(std::make_unique<H5Out>(stem_ + ".h5", resume ? H5Mode::ReadWrite : H5Mode::Truncate)) {
    if (!resume) write_xdmf();
}

ParticleSnapshotWriter::~ParticleSnapshotWriter() = default;

void ParticleSnapshotWriter::write(double t, const ParticleState& s, const BoxGeometry& box,
                                   const std::vector<PairForce>* pairs) {
    const std::size_t n = s.size();
    const std::string g = frame_group(times_.size());
    auto xyz = [&](const ParticleArray& a, const ParticleArray& b, const ParticleArray& c) {
        std::vector<double> out(3 * n);
        for (std::size_t i = 0; i < n; ++i) {
            out[3 * i] = a[i];
            out[3 * i + 1] = b[i];
            out[3 * i + 2] = c[i];
        }
        return out;
    };
    h5_->write_2d(g + "/position", xyz(s.x, s.y, s.z), n, 3, "d_p");
    h5_->write_2d(g + "/velocity", xyz(s.vx, s.vy, s.vz), n, 3, "sqrt(g d_p)");
    h5_->write_2d(g + "/angular_velocity", xyz(s.wx, s.wy, s.wz), n, 3, "sqrt(g/d_p)");
    h5_->write(g + "/contacts", contact_counts(s, box, pairs));
    h5_->set_attribute(g, "time", t);
    h5_->set_attribute("/", "box_x", box.L[0]);
    h5_->set_attribute("/", "box_y", box.L[1]);
    h5_->set_attribute("/", "box_z", box.L[2]);
    h5_->flush();
    times_.push_back(t);
    sizes_.push_back(n);
    write_xdmf();
}

void ParticleSnapshotWriter::write_xdmf() const {
    const std::string h5 = basename_of(h5_path());
    std::ostringstream x;
    x << std::setprecision(17);
    x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      << "<Xdmf Version=\"3.0\">\n <Domain>\n"
      << "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (std::size_t f = 0; f < times_.size(); ++f) {
        const std::string g = frame_group(f);
        const std::uint64_t n = sizes_[f];
        auto item = [&](const std::string& name, bool vector, bool integer) {
            std::ostringstream d;
            d << "<DataItem Dimensions=\"" << n << (vector ? " 3" : "") << "\" NumberType=\""
              << (integer ? "Int\" Precision=\"4" : "Float\" Precision=\"8") << "\" Format=\"HDF\">"
              << h5 << ":" << g << "/" << name << "</DataItem>";
            return d.str();
        };
        x << "   <Grid Name=\"frame" << f << "\" GridType=\"Uniform\">\n"
          << "    <Time Value=\"" << times_[f] << "\"/>\n"
          << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
          << "\" NodesPerElement=\"1\"/>\n"
          << "    <Geometry GeometryType=\"XYZ\">" << item("position", true, false)
          << "</Geometry>\n";
        for (const char* a : {"velocity", "angular_velocity"})
            x << "    <Attribute Name=\"" << a << "\" AttributeType=\"Vector\" Center=\"Node\">"
              << item(a, true, false) << "</Attribute>\n";
        x << "    <Attribute Name=\"contacts\" AttributeType=\"Scalar\" Center=\"Node\">"
          << item("contacts", false, true) << "</Attribute>\n   </Grid>\n";
    }
    x << "  </Grid>\n </Domain>\n</Xdmf>\n";
    // Write-then-rename so a reader never sees a half-written index.
    const std::string tmp = xdmf_path() + ".tmp";
    {
        std::ofstream out(tmp);
        out << x.str();
        if (!out) throw RunError("cannot write " + tmp);
    }
    if (std::rename(tmp.c_str(), xdmf_path().c_str()) != 0)
        throw RunError("cannot rename " + tmp + " to " + xdmf_path());
}

std::vector<std::uint8_t> ParticleSnapshotWriter::save_state() const {
    ByteWriter w;
    w.put(writer_magic);
    w.put_vector(times_);
    w.put_vector(sizes_);
    return w.take();
}

void ParticleSnapshotWriter::restore_state(const std::vector<std::uint8_t>& bytes) {
    ByteReader r(bytes, "particle snapshot writer");
    if (r.get<std::uint32_t>() != writer_magic) r.fail();
    auto times = r.get_vector<double>();
    auto sizes = r.get_vector<std::uint64_t>();
    if (!r.done() || times.size() != sizes.size()) r.fail();
    times_ = std::move(times);
    sizes_ = std::move(sizes);
    write_xdmf();
}

}  // namespace bedwave::dem
