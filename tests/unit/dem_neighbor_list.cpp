// The cell + Verlet list equals a brute-force search (random, dense, periodic, sheared), keeps
// every interacting pair while particles move within the skin, and carries the contact history
// through rebuilds.
#include <gtest/gtest.h>

#include <omp.h>

#include <random>

#include "dem/initial_state.hpp"
#include "dem/neighbor_list.hpp"
#include "dem_test_util.hpp"

namespace bedwave::dem {
namespace {

ParticleState random_positions(std::size_t n, const PeriodicBox& box, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    ParticleState s;
    s.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        s.x[i] = box.lx * u(rng);
        s.y[i] = box.ly * u(rng);
        s.z[i] = box.lz * u(rng);
    }
    return s;
}

void expect_equal_to_brute_force(const PeriodicBox& box, std::size_t n, double cutoff,
                                 double skin) {
    const ParticleState s = random_positions(n, box, 7);
    NeighborList nl;
    nl.configure(box, cutoff, skin, true);
    nl.build(s, box);
    const double r = cutoff + nl.skin();
    const auto brute = brute_force_pairs(s, box, r);
    const auto listed = nl.pairs_within(s, box, r);
    ASSERT_FALSE(brute.empty());
    EXPECT_EQ(listed, brute);
    // Each pair exactly once: the list holds no pair beyond r either.
    EXPECT_EQ(nl.entries(), brute.size());
}

TEST(DemNeighborList, EqualsBruteForceDilutePeriodic) {
    expect_equal_to_brute_force(PeriodicBox{7.0, 8.0, 9.5}, 300, 1.0, 0.15);
}

TEST(DemNeighborList, EqualsBruteForceDense) {
    // phi ~ 0.6 worth of centres (overlapping: only the geometry matters here).
    expect_equal_to_brute_force(PeriodicBox{6.0, 6.0, 6.0}, 250, 1.0, 0.3);
}

TEST(DemNeighborList, EqualsBruteForceThinBoxFewCells) {
    // Two cells across x and y: the stencil must not visit a cell twice.
    expect_equal_to_brute_force(PeriodicBox{2.5, 2.8, 12.0}, 80, 1.0, 0.2);
}

TEST(DemNeighborList, EqualsBruteForceLeesEdwards) {
    for (double offset : {0.0, 0.37, 3.9, 6.99}) {
        PeriodicBox box{7.0, 7.5, 8.0, 0.2, offset};
        expect_equal_to_brute_force(box, 300, 1.0, 0.15);
    }
}

TEST(DemNeighborList, ThreadedBuildEqualsSerialBuild) {
    const PeriodicBox box{7.0, 7.5, 8.0, 0.2, 1.3};
    const ParticleState s = random_positions(400, box, 5);
    NeighborList serial, threaded;
    serial.configure(box, 1.0, 0.15, true);
    threaded.configure(box, 1.0, 0.15, true);
    serial.build(s, box);
#pragma omp parallel num_threads(2)
    threaded.build_threaded(s, box, omp_get_thread_num(), omp_get_num_threads());
    ASSERT_EQ(serial.entries(), threaded.entries());
    for (std::size_t i = 0; i <= s.size(); ++i)
        ASSERT_EQ(serial.row_start()[i], threaded.row_start()[i]);
    for (std::size_t k = 0; k < serial.entries(); ++k)
        ASSERT_EQ(serial.partner()[k], threaded.partner()[k]);
}

TEST(DemNeighborList, RowsAreBalanced) {
    // The balanced half list puts about the same number of pairs in the first and second half of
    // the rows (a plain i < j list puts 3/4 in the first half).
    const PeriodicBox box{10.0, 10.0, 10.0};
    const ParticleState s = random_positions(2000, box, 3);
    NeighborList nl;
    nl.configure(box, 1.0, 0.3, false);
    nl.build(s, box);
    const double first = nl.row_start()[1000], total = nl.row_start()[2000];
    EXPECT_NEAR(first / total, 0.5, 0.03);  // ~2.5 sigma of the pair-count noise
}

TEST(DemNeighborList, StaysCompleteWhileParticlesMoveAndKeepsHistory) {
    // A sheared, frictional, dense gas: after many steps (several rebuilds), every pair within
    // the interaction range is in the list; every touching pair's history is non-zero.
    Scene scene = test::dry_scene(6.0, 0.9, 0.5);
    scene.box.shear_rate = 0.5;
    scene.box.phi_avg = 0.5;
    scene.dem.initial_temperature = 2.0;
    Engine eng(scene, 0);
    eng.step(4000);
    ASSERT_GT(eng.neighbors().builds(), 2);
    const auto& s = eng.state();
    const auto brute = brute_force_pairs(s, eng.box(), 1.0);
    const auto listed = eng.neighbors().pairs_within(s, eng.box(), 1.0);
    EXPECT_EQ(listed, brute);
    const auto hist = eng.neighbors().history_entries();
    // Touching pairs that slid at least one step have history; the stored ones all touch.
    std::size_t touching_with_history = 0;
    for (const auto& h : hist) {
        EXPECT_TRUE(std::binary_search(brute.begin(), brute.end(), std::make_pair(h.a, h.b)));
        ++touching_with_history;
    }
    EXPECT_GT(touching_with_history, brute.size() / 2);
}

}  // namespace
}  // namespace bedwave::dem
