#include "dem_lammps/lammps_observe.hpp"

#if defined(BEDWAVE_HAVE_LAMMPS)

#define LAMMPS_LIB_MPI 1
#include <library.h>

#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "dem/contact_law.hpp"

namespace bedwave::dem {

namespace {

void gather3(LammpsInstance& lmp, const char* name, std::vector<double>& buf, std::size_t n) {
    buf.assign(3 * n, 0.0);
    std::string nm = name;
    lammps_gather_atoms(lmp.handle(), nm.data(), 1, 3, buf.data());
}

double wrap(double a, double l) {
    a -= l * std::floor(a / l);
    return a < l ? a : 0.0;
}

}  // namespace

ParticleState gather_particles(LammpsInstance& lmp, std::size_t n, const PeriodicBox& box) {
    ParticleState s;
    s.resize(n);
    std::vector<double> buf;
    gather3(lmp, "x", buf, n);
    std::vector<double> vbuf;
    gather3(lmp, "v", vbuf, n);
    for (std::size_t k = 0; k < n; ++k) {
        s.vx[k] = vbuf[3 * k];
        s.vy[k] = vbuf[3 * k + 1];
        s.vz[k] = vbuf[3 * k + 2];
    }
    if (box.shear_rate != 0.0) {
        // An atom LAMMPS has not remapped yet (it does so when it re-neighbours) may sit
        // outside [0, L_y): its Lees-Edwards image (x shifted by the offset, v_x by the jump).
        for (std::size_t k = 0; k < n; ++k) {
            s.x[k] = buf[3 * k];
            s.y[k] = buf[3 * k + 1];
            s.z[k] = buf[3 * k + 2];
            box.wrap(s.x[k], s.y[k], s.z[k], s.vx[k]);
        }
    } else {
        for (std::size_t k = 0; k < n; ++k) {
            s.x[k] = wrap(buf[3 * k], box.lx);
            s.y[k] = wrap(buf[3 * k + 1], box.ly);
            s.z[k] = wrap(buf[3 * k + 2], box.lz);
        }
    }
    gather3(lmp, "omega", buf, n);
    for (std::size_t k = 0; k < n; ++k) {
        s.wx[k] = buf[3 * k];
        s.wy[k] = buf[3 * k + 1];
        s.wz[k] = buf[3 * k + 2];
    }
    return s;
}

std::vector<PairForce> gather_pair_forces(LammpsInstance& lmp, const ParticleState& s,
                                          const PeriodicBox& box) {
    void* h = lmp.handle();
    char pair_id[] = "bw_pair", prop_id[] = "bw_prop";
    auto** pf =
        static_cast<double**>(lammps_extract_compute(h, pair_id, LMP_STYLE_LOCAL, LMP_TYPE_ARRAY));
    auto** pp =
        static_cast<double**>(lammps_extract_compute(h, prop_id, LMP_STYLE_LOCAL, LMP_TYPE_ARRAY));
    const int* rows_f =
        static_cast<int*>(lammps_extract_compute(h, pair_id, LMP_STYLE_LOCAL, LMP_SIZE_ROWS));
    const int* rows_p =
        static_cast<int*>(lammps_extract_compute(h, prop_id, LMP_STYLE_LOCAL, LMP_SIZE_ROWS));
    const int nf = rows_f ? *rows_f : 0, np = rows_p ? *rows_p : 0;
    int mismatch = nf != np ? 1 : 0;
    // Row: patom1, patom2, dist, f_x, f_y, f_z (normal + tangential).
    constexpr int kCols = 6;
    std::vector<double> mine(static_cast<std::size_t>(kCols * (mismatch ? 0 : nf)));
    for (int r = 0; r < (mismatch ? 0 : nf); ++r) {
        double* o = &mine[static_cast<std::size_t>(kCols * r)];
        o[0] = pp[r][0];
        o[1] = pp[r][1];
        o[2] = pf[r][0];
        // The tangential part only for touching pairs: under hybrid/overlay gran's single() is
        // not called beyond contact (its cut-off is the contact distance) and p1..p3 would
        // repeat the previous pair's.
        const double t = pf[r][0] < 1.0 ? 1.0 : 0.0;
        o[3] = pf[r][1] + t * pf[r][4];
        o[4] = pf[r][2] + t * pf[r][5];
        o[5] = pf[r][3] + t * pf[r][6];
    }
    MPI_Allreduce(MPI_IN_PLACE, &mismatch, 1, MPI_INT, MPI_MAX, lmp.comm());
    if (mismatch) {
        throw RunError(
            "LAMMPS backend: compute pair/local and property/local returned different "
            "pair counts; the pair forces cannot be matched to atom IDs");
    }
    const int count = static_cast<int>(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(lmp.size())), displs(counts.size(), 0);
    MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, lmp.comm());
    int total = 0;
    for (std::size_t r = 0; r < counts.size(); ++r) {
        displs[r] = total;
        total += counts[r];
    }
    std::vector<double> all(static_cast<std::size_t>(total));
    MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), displs.data(),
                   MPI_DOUBLE, lmp.comm());

    std::vector<PairForce> out;
    out.reserve(static_cast<std::size_t>(total / kCols));
    const auto n = static_cast<long long>(s.size());
    for (int r = 0; r < total / kCols; ++r) {
        const double* o = &all[static_cast<std::size_t>(kCols * r)];
        long long a = std::llround(o[0]) - 1, b = std::llround(o[1]) - 1;
        if (a < 0 || b < 0 || a >= n || b >= n || a == b) {
            throw RunError("LAMMPS backend: pair with atom IDs " + std::to_string(a + 1) + ", " +
                           std::to_string(b + 1) + " outside 1.." + std::to_string(n));
        }
        const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
        double dx = s.x[ia] - s.x[ib], dy = s.y[ia] - s.y[ib], dz = s.z[ia] - s.z[ib];
        if (box.shear_rate != 0.0) {
            box.minimum_image<true>(dx, dy, dz);
        } else {
            box.minimum_image<false>(dx, dy, dz);
        }
        const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
        // The gathered positions are the ones LAMMPS used (ghosts are exact images): only a
        // row matched to the wrong pair can differ by more than round-off.
        if (std::fabs(d - o[2]) > 1e-9) {
            throw RunError("LAMMPS backend: pair (" + std::to_string(a + 1) + ", " +
                           std::to_string(b + 1) + ") has distance " + std::to_string(o[2]) +
                           " in LAMMPS but " + std::to_string(d) +
                           " from the positions: pair/local and property/local rows disagree");
        }
        const double sg = a < b ? 1.0 : -1.0;  // PairForce has i < j
        out.push_back(PairForce{static_cast<std::uint32_t>(std::min(a, b)),
                                static_cast<std::uint32_t>(std::max(a, b)),
                                {sg * dx, sg * dy, sg * dz},
                                {sg * o[3], sg * o[4], sg * o[5]},
                                d < 1.0});
    }
    return out;
}

}  // namespace bedwave::dem

#endif  // BEDWAVE_HAVE_LAMMPS
