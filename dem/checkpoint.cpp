#include "dem/checkpoint.hpp"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/byte_file.hpp"
#include "core/errors.hpp"

namespace bedwave::dem {

namespace {

constexpr char kMagic[8] = {'B', 'W', 'D', 'E', 'M', 'C', 'K', 'P'};
constexpr char kTrailer[8] = {'B', 'W', 'E', 'N', 'D', '-', '-', '-'};

class Writer {
  public:
    explicit Writer(std::ostream& o) : o_(o) {}
    template <class T>
    void pod(const T& v) {
        o_.write(reinterpret_cast<const char*>(&v), sizeof(T));
    }
    template <class T, class A>
    void vec(const std::vector<T, A>& v) {
        pod(static_cast<std::uint64_t>(v.size()));
        if (!v.empty()) o_.write(reinterpret_cast<const char*>(v.data()), sizeof(T) * v.size());
    }

  private:
    std::ostream& o_;
};

class Reader {
  public:
    Reader(std::istream& i, std::string path) : i_(i), path_(std::move(path)) {}
    template <class T>
    void pod(T& v) {
        i_.read(reinterpret_cast<char*>(&v), sizeof(T));
        check();
    }
    template <class T, class A>
    void vec(std::vector<T, A>& v) {
        std::uint64_t n = 0;
        pod(n);
        if (n > (1ULL << 34)) fail("implausible array length");
        v.resize(n);
        if (n)
            i_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(sizeof(T) * n));
        check();
    }
    [[noreturn]] void fail(const std::string& why) const {
        throw RunError("checkpoint " + path_ + ": " + why);
    }

  private:
    void check() const {
        if (!i_) fail("truncated or unreadable");
    }
    std::istream& i_;
    std::string path_;
};

void particles_io(Writer& w, const ParticleState& s) {
    for (const auto* v : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz}) w.vec(*v);
    w.vec(s.id);
}
void particles_io(Reader& r, ParticleState& s) {
    for (auto* v : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz}) r.vec(*v);
    r.vec(s.id);
}

}  // namespace

void write_checkpoint(const std::string& path, const Checkpoint& c) {
    const std::string tmp = path + ".tmp";
    {
        std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
        if (!o) throw RunError("cannot write checkpoint " + tmp);
        Writer w(o);
        o.write(kMagic, sizeof kMagic);
        w.pod(kCheckpointVersion);
        w.pod(c.particles);
        w.pod(c.dt);
        w.pod(c.seed);
        w.pod(c.realization);
        w.pod(c.threads);
        w.pod(c.phase);
        w.pod(c.average_start_step);
        w.pod(c.average_snapshots);
        w.pod(c.sum_temperature);
        w.pod(c.sum_pressure);
        w.pod(c.sum_u);
        w.pod(c.sum_u_grid);
        w.pod(c.spinup_converged);
        const auto& ts = c.timeseries;
        for (const auto* v : {&ts.t, &ts.temperature, &ts.kinetic_energy, &ts.superficial_velocity,
                              &ts.superficial_velocity_grid, &ts.pressure})
            w.vec(*v);
        const auto& e = c.engine;
        particles_io(w, e.particles);
        for (const auto* v : {&e.fx, &e.fy, &e.fz, &e.tx, &e.ty, &e.tz}) w.vec(*v);
        w.vec(e.history);
        w.pod(e.offset);
        w.pod(e.u_sup);
        w.pod(e.step);
        w.pod(e.moved);
        w.pod(e.offset_moved);
        w.vec(c.sink_state);
        w.vec(std::vector<char>(c.backend.begin(), c.backend.end()));
        w.vec(c.backend_state);
        w.pod(c.coupling_steps);
        o.write(kTrailer, sizeof kTrailer);
        o.flush();
        if (!o) throw RunError("error while writing checkpoint " + tmp);
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw RunError("cannot rename " + tmp + " to " + path + ": " + ec.message());
}

std::vector<std::uint8_t> read_checkpoint_bytes(const std::string& path) {
    try {
        return read_file_bytes(path);
    } catch (const RunError&) {
        return {};
    }
}

Checkpoint parse_checkpoint(const std::vector<std::uint8_t>& bytes, const std::string& path) {
    std::istringstream i(std::string(bytes.begin(), bytes.end()), std::ios::binary);
    Reader r(i, path);
    char magic[8];
    i.read(magic, sizeof magic);
    if (!i || std::memcmp(magic, kMagic, sizeof magic) != 0) r.fail("not a bedwave DEM checkpoint");
    std::uint32_t version = 0;
    r.pod(version);
    if (version < 2 || version > kCheckpointVersion)
        r.fail("format version " + std::to_string(version) + ", this build reads 2 to " +
               std::to_string(kCheckpointVersion));
    Checkpoint c;
    r.pod(c.particles);
    r.pod(c.dt);
    r.pod(c.seed);
    r.pod(c.realization);
    r.pod(c.threads);
    r.pod(c.phase);
    r.pod(c.average_start_step);
    r.pod(c.average_snapshots);
    r.pod(c.sum_temperature);
    r.pod(c.sum_pressure);
    r.pod(c.sum_u);
    r.pod(c.sum_u_grid);
    r.pod(c.spinup_converged);
    auto& ts = c.timeseries;
    for (auto* v : {&ts.t, &ts.temperature, &ts.kinetic_energy, &ts.superficial_velocity,
                    &ts.superficial_velocity_grid, &ts.pressure})
        r.vec(*v);
    auto& e = c.engine;
    particles_io(r, e.particles);
    for (auto* v : {&e.fx, &e.fy, &e.fz, &e.tx, &e.ty, &e.tz}) r.vec(*v);
    r.vec(e.history);
    r.pod(e.offset);
    r.pod(e.u_sup);
    r.pod(e.step);
    r.pod(e.moved);
    r.pod(e.offset_moved);
    r.vec(c.sink_state);
    if (version >= 3) {
        std::vector<char> name;
        r.vec(name);
        c.backend.assign(name.begin(), name.end());
        r.vec(c.backend_state);
    }
    if (version >= 4) r.pod(c.coupling_steps);
    char trailer[8];
    i.read(trailer, sizeof trailer);
    if (!i || std::memcmp(trailer, kTrailer, sizeof trailer) != 0) r.fail("missing end marker");
    return c;
}

}  // namespace bedwave::dem
