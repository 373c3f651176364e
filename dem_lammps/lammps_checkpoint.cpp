#include "dem_lammps/lammps_checkpoint.hpp"

#include <string>

#include "dem/observers_bytes.hpp"

#if defined(BEDWAVE_HAVE_LAMMPS)
#include <dlfcn.h>
#include <library.h>
#endif

namespace bedwave::dem {

namespace {
constexpr std::uint64_t kMagic = 0x314b43504d4c5742ULL;  // "BWLMPCK1" in little-endian bytes
}  // namespace

std::vector<std::uint8_t> LammpsCheckpoint::encode() const {
    ByteWriter w;
    w.put(kMagic);
    w.put(steps);
    w.put(ranks);
    w.put(pair_instance_base);
    w.put(history_instance);
    w.put(u_sup);
    w.put(phi_reached_one);
    w.put_bytes(restart);
    return w.take();
}

LammpsCheckpoint LammpsCheckpoint::decode(const std::vector<std::uint8_t>& bytes) {
    ByteReader r(bytes, "LAMMPS backend");
    if (bytes.size() < sizeof kMagic || r.get<std::uint64_t>() != kMagic) r.fail();
    LammpsCheckpoint c;
    c.steps = r.get<std::int64_t>();
    c.ranks = r.get<std::int32_t>();
    c.pair_instance_base = r.get<std::int32_t>();
    c.history_instance = r.get<std::int32_t>();
    c.u_sup = r.get<std::array<double, 3>>();
    c.phi_reached_one = r.get<std::int32_t>();
    c.restart = r.get_vector<std::uint8_t>();
    if (!r.done()) r.fail();
    return c;
}

#if defined(BEDWAVE_HAVE_LAMMPS)

int* lammps_pair_instance_counter() {
    static int* const p =
        static_cast<int*>(::dlsym(RTLD_DEFAULT, "_ZN9LAMMPS_NS4Pair14instance_totalE"));
    return p;
}

int lammps_history_instance(void* lmp, bool dummy) {
    // The names gran/hooke/history gives its history fix (pair_gran_hooke_history.cpp).
    const std::string prefix = dummy ? "NEIGH_HISTORY_HH_DUMMY" : "NEIGH_HISTORY_HH";
    const int n = lammps_id_count(lmp, "fix");
    char buf[256];
    for (int k = 0; k < n; ++k) {
        if (!lammps_id_name(lmp, "fix", k, buf, static_cast<int>(sizeof buf))) continue;
        const std::string id(buf);
        if (id.rfind(prefix, 0) != 0) continue;
        const std::string num = id.substr(prefix.size());
        if (!num.empty() && num.size() < 9 &&
            num.find_first_not_of("0123456789") == std::string::npos)
            return std::stoi(num);
    }
    return -1;
}

#endif  // BEDWAVE_HAVE_LAMMPS

}  // namespace bedwave::dem
