#include "dem_lammps/lammps_segment_forces.hpp"

#if defined(BEDWAVE_HAVE_LAMMPS)

#include <algorithm>
#include <unordered_map>

namespace bedwave::dem {

namespace {
constexpr int kValues = 9;
}

void SegmentForces::save(std::int64_t step, int nlocal, const int* ids, double** f, double** torque,
                         double** f_ext) {
    const auto n = static_cast<std::size_t>(std::max(nlocal, 0));
    ids_.assign(ids, ids + n);
    values_.resize(kValues * n);
    for (std::size_t i = 0; i < n; ++i) {
        double* v = &values_[kValues * i];
        for (int a = 0; a < 3; ++a) {
            v[a] = f[i][a];
            v[3 + a] = torque[i][a];
            v[6 + a] = f_ext[i][a];
        }
    }
    saved_step_ = step;
}

bool SegmentForces::locate(int nlocal, const int* ids, std::vector<std::size_t>& slot) const {
    const auto n = static_cast<std::size_t>(std::max(nlocal, 0));
    slot.resize(n);
    // A run with `pre no` keeps the atoms where they were; a full setup may have re-ordered
    // them (the first segment after the start-up run of a sheared box).
    if (n == ids_.size() && std::equal(ids, ids + n, ids_.begin())) {
        for (std::size_t i = 0; i < n; ++i) slot[i] = i;
        return true;
    }
    std::unordered_map<int, std::size_t> where;
    for (std::size_t k = 0; k < ids_.size(); ++k) where.emplace(ids_[k], k);
    for (std::size_t i = 0; i < n; ++i) {
        const auto it = where.find(ids[i]);
        if (it == where.end()) return false;
        slot[i] = it->second;
    }
    return true;
}

void SegmentForces::restore(const std::vector<std::size_t>& slot, double** f, double** torque,
                            double** f_ext) const {
    for (std::size_t i = 0; i < slot.size(); ++i) {
        const double* v = &values_[kValues * slot[i]];
        for (int a = 0; a < 3; ++a) {
            f[i][a] = v[a];
            torque[i][a] = v[3 + a];
            f_ext[i][a] = v[6 + a];
        }
    }
}

}  // namespace bedwave::dem

#endif  // BEDWAVE_HAVE_LAMMPS
