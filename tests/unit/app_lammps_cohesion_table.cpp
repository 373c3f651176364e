// The cohesion table of the LAMMPS backend (dem_lammps/lammps_cohesion_table.*): the native
// Hamaker law with a minimum separation (dem/contact/cohesion_hamaker.hpp) as LAMMPS's linear
// table interpolates it. Runs without LAMMPS: the interpolation is LAMMPS's (pair_table.cpp,
// `match` case) written out, and the LAMMPS runs in
// tests/verification/app_lammps_cohesion_shear.cpp check the same numbers through LAMMPS itself.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/errors.hpp"
#include "core/scene.hpp"
#include "dem/contact_law.hpp"
#include "dem_lammps/lammps_cohesion_table.hpp"

using namespace bedwave;
using namespace bedwave::dem;

namespace {

ContactParams cohesive(double bo, double delta) {
    ParticlesConfig p;
    p.bond_number = bo;
    p.min_separation = delta;
    return ContactParams::derive(p);
}

}  // namespace

TEST(LammpsCohesionTable, KinkOnAPointRangeFromMaxOverlapToCutoff) {
    const ContactParams cp = cohesive(2.0, 8e-6);
    const CohesionTable t = CohesionTable::design(cp);
    EXPECT_DOUBLE_EQ(t.r_hi, cp.cutoff());
    EXPECT_NEAR(t.rsq(t.kink), (1.0 + 8e-6) * (1.0 + 8e-6), 1e-14);
    EXPECT_NEAR(t.rsq(t.points - 1), cp.cutoff() * cp.cutoff(), 1e-14);
    EXPECT_LE(t.r_lo, 1.0 - CohesionTable::kMaxOverlap);
    EXPECT_GT(t.r_lo, 1.0 - CohesionTable::kMaxOverlap - 1e-6);
    // N ~ 2 kMaxOverlap / (0.02 delta): a quarter million points at the default delta.
    EXPECT_GT(t.points, 200000);
    EXPECT_LT(t.points, 300000);
}

TEST(LammpsCohesionTable, InterpolationErrorBelow1e4OfTheNativeForce) {
    for (double delta : {8e-6, 2e-5}) {
        const ContactParams cp = cohesive(2.0, delta);
        const CohesionTable t = CohesionTable::design(cp);
        const double err = t.max_relative_error(7);
        std::printf("delta %g: %lld points, max relative interpolation error %.3g\n", delta,
                    t.points, err);
        EXPECT_LT(err, 1e-4) << delta;
        // Not vacuous: the error is the curvature's, largest just above the kink.
        EXPECT_GT(err, 1e-6) << delta;
        // Exact where the force is constant (inside the minimum separation, overlaps).
        for (double r : {0.99, 0.9999, 1.0, 1.0 + 0.5 * delta})
            EXPECT_NEAR(t.interpolated_force(r), -cp.cohesion_force, 1e-12 * cp.cohesion_force);
        // The native law at a few gaps (attractive, 1e-4 of the contact value at the cut-off).
        // (r - 1 loses the last digits of delta: 1e-9 relative.)
        EXPECT_NEAR(t.native_force(1.0 + 2.0 * delta), -cp.cohesion_force / 4.0,
                    1e-9 * cp.cohesion_force);
        EXPECT_NEAR(t.native_force(cp.cutoff()), -1e-4 * cp.cohesion_force,
                    1e-13 * cp.cohesion_force);
    }
}

TEST(LammpsCohesionTable, FileHasTheHeaderAndPointsLammpsReads) {
    const CohesionTable t = CohesionTable::design(cohesive(2.0, 2e-5));
    const auto path = std::filesystem::temp_directory_path() / "bedwave_test_cohesion.table";
    ASSERT_TRUE(t.write(path.string(), "KEY"));
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line) && line != "KEY") {
    }
    ASSERT_EQ(line, "KEY");
    std::getline(in, line);
    EXPECT_EQ(line, "N " + std::to_string(t.points) + " RSQ " + t.range_text());
    std::getline(in, line);  // blank
    long long rows = 0, idx = 0;
    double r = 0, e = 0, f = 0, e_prev = -1e300;
    bool monotone = true;
    while (in >> idx >> r >> e >> f) {
        ++rows;
        if (idx == t.kink + 1) {
            EXPECT_NEAR(f, -2.0 * kMass, 1e-9);
        }
        // E = Int_r^r_hi F: rises towards 0 at the cut-off.
        monotone = monotone && e >= e_prev;
        e_prev = e;
    }
    EXPECT_EQ(rows, t.points);
    EXPECT_TRUE(monotone);
    EXPECT_NEAR(e, 0.0, 1e-18);
    EXPECT_NEAR(r, t.r_hi, 1e-15);
    std::filesystem::remove(path);
}

TEST(LammpsCohesionTable, TinyMinSeparationIsRefusedByName) {
    try {
        (void)CohesionTable::design(cohesive(2.0, 1e-8));
        FAIL() << "no refusal";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "particles.min_separation") << e.what();
        EXPECT_NE(std::string(e.what()).find("cohesion table"), std::string::npos) << e.what();
    }
}
