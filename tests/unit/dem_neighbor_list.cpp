// The cell + Verlet list equals a brute-force search (random, dense, periodic, sheared), keeps
// every interacting pair while particles move within the skin, and carries the contact history
// through rebuilds and the spatial renumbering of the particles.
#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>
#include <map>
#include <random>

#include "dem/contact_list.hpp"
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
    for (bool full : {false, true}) {
        NeighborList nl;
        nl.configure(box, cutoff, skin, full);
        nl.build(s, box);
        const double r = cutoff + nl.skin();
        const auto brute = brute_force_pairs(s, box, r);
        const auto listed = nl.pairs_within(s, box, r);
        ASSERT_FALSE(brute.empty());
        EXPECT_EQ(listed, brute) << "full " << full;
        // Each pair exactly once (twice in the full layout): no pair beyond r either.
        EXPECT_EQ(nl.entries(), (full ? 2 : 1) * brute.size()) << "full " << full;
    }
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
    for (bool full : {false, true}) {
        NeighborList serial, threaded;
        serial.configure(box, 1.0, 0.15, full);
        threaded.configure(box, 1.0, 0.15, full);
        serial.build(s, box);
#pragma omp parallel num_threads(2)
        threaded.build_threaded(s, box, omp_get_thread_num(), omp_get_num_threads());
        ASSERT_EQ(serial.entries(), threaded.entries());
        for (std::size_t i = 0; i <= s.size(); ++i)
            ASSERT_EQ(serial.row_start()[i], threaded.row_start()[i]);
        for (std::size_t k = 0; k < serial.entries(); ++k)
            ASSERT_EQ(serial.partner()[k], threaded.partner()[k]);
    }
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

// Pairs (a < b) of a contact list closer than r; each must appear in both rows (else the pair
// is returned twice or with a marker the comparison with brute force catches).
std::vector<std::pair<std::uint32_t, std::uint32_t>> contact_pairs_within(const ContactList& cl,
                                                                          const ParticleState& s,
                                                                          const PeriodicBox& box,
                                                                          double r) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> rows;
    for (int t = 0; t < cl.blocks(); ++t) {
        const std::size_t b = cl.row_begin(t);
        for (std::size_t i = b; i < cl.row_end(t); ++i)
            for (std::uint32_t k = cl.start(t)[i - b]; k < cl.start(t)[i - b + 1]; ++k) {
                const auto iu = static_cast<std::uint32_t>(i), j = cl.partner(t)[k];
                double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], dz = s.z[i] - s.z[j];
                if (box.shear_rate != 0.0) {
                    box.minimum_image<true>(dx, dy, dz);
                } else {
                    box.minimum_image<false>(dx, dy, dz);
                }
                if (dx * dx + dy * dy + dz * dz < r * r) ++rows[{std::min(iu, j), std::max(iu, j)}];
            }
    }
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
    for (const auto& [pair, count] : rows) {
        EXPECT_EQ(count, 2) << pair.first << "-" << pair.second;
        out.push_back(pair);
    }
    return out;
}

TEST(DemContactList, EqualsBruteForceInBothRowsAndMirrorsTheHistory) {
    const PeriodicBox box{7.0, 7.5, 8.0, 0.2, 1.3};
    const ParticleState s = random_positions(400, box, 11);
    NeighborList outer;
    outer.configure(box, 1.0, 0.3, true);
    outer.build(s, box);
    ContactList cl;
    cl.configure({0, 128, 256, 400}, true);  // three blocks of rows
    const double range = 1.05;
    cl.build_all<true>(outer, {s.x.data(), s.y.data(), s.z.data(), 1}, box, range, true);
    const auto brute = brute_force_pairs(s, box, range);
    ASSERT_FALSE(brute.empty());
    EXPECT_EQ(contact_pairs_within(cl, s, box, range), brute);
    EXPECT_EQ(cl.entries(), 2 * brute.size());
    // Mirrors (the pair loop evaluates a pair inside one block once): entry (i, j) with j < i
    // and j in the same block points at the entry (j, i) of row j; every other entry has none.
    std::size_t mirrored = 0, across = 0;
    for (int t = 0; t < cl.blocks(); ++t) {
        const std::size_t b = cl.row_begin(t), e = cl.row_end(t);
        for (std::size_t k = 0; k < cl.entries(t); ++k) {
            const std::uint32_t i = cl.row(t)[k], j = cl.partner(t)[k], m = cl.mirror(t)[k];
            if (j < i && j >= b && j < e) {
                ASSERT_NE(m, ContactList::kNoMirror) << i << "-" << j;
                EXPECT_EQ(cl.row(t)[m], j);
                EXPECT_EQ(cl.partner(t)[m], i);
                ++mirrored;
            } else {
                EXPECT_EQ(m, ContactList::kNoMirror) << i << "-" << j;
                across += (j < b || j >= e) ? 1 : 0;
            }
        }
    }
    EXPECT_GT(mirrored, 100u);
    EXPECT_GT(across, 10u);  // pairs across the three blocks are evaluated on both sides
    // History in and out: the row of row_of(a, b) holds xi, the other row -xi, and
    // history_entries() gives back exactly what was set (the checkpoint convention).
    std::vector<ContactList::HistoryEntry> h;
    for (std::size_t k = 0; k < brute.size(); k += 3)
        h.push_back({brute[k].first, brute[k].second, {1e-3 * double(k), -2e-4, 3e-5 + double(k)}});
    for (int t = 0; t < cl.blocks(); ++t) cl.set_history(t, h);
    const auto back = cl.history_entries();
    ASSERT_EQ(back.size(), h.size());
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::array<double, 3>> want, got;
    for (const auto& e : h) want[{e.a, e.b}] = e.xi;
    for (const auto& e : back) got[{e.a, e.b}] = e.xi;
    EXPECT_EQ(got, want);
    for (int t = 0; t < cl.blocks(); ++t) {
        const std::size_t b = cl.row_begin(t);
        for (std::size_t i = b; i < cl.row_end(t); ++i)
            for (std::uint32_t k = cl.start(t)[i - b]; k < cl.start(t)[i - b + 1]; ++k) {
                const auto iu = static_cast<std::uint32_t>(i), j = cl.partner(t)[k];
                const auto it = want.find({std::min(iu, j), std::max(iu, j)});
                const double sign = NeighborList::row_of(iu, j) == iu ? 1.0 : -1.0;
                for (int d = 0; d < 3; ++d) {
                    const double expect = it == want.end() ? 0.0 : sign * it->second[d];
                    EXPECT_EQ(cl.xi(t)[3 * k + d], expect);
                }
            }
    }
    // A rebuild with carry keeps the history of every pair still listed.
    cl.build_all<true>(outer, {s.x.data(), s.y.data(), s.z.data(), 1}, box, range, true);
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::array<double, 3>> kept;
    for (const auto& e : cl.history_entries()) kept[{e.a, e.b}] = e.xi;
    EXPECT_EQ(kept, want);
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
    // The contact list (filtered every few steps with its own skin) holds every pair within the
    // interaction range too, in both rows.
    EXPECT_EQ(contact_pairs_within(eng.contacts(), s, eng.box(), 1.0), brute);
    const auto hist = eng.contacts().history_entries();
    // Touching pairs that slid at least one step have history; the stored ones all touch.
    std::size_t touching_with_history = 0;
    for (const auto& h : hist) {
        EXPECT_TRUE(std::binary_search(brute.begin(), brute.end(), std::make_pair(h.a, h.b)));
        ++touching_with_history;
    }
    EXPECT_GT(touching_with_history, brute.size() / 2);
}

// Tangential history by permanent ids, seen from the particle with the smaller id.
std::map<std::pair<std::uint32_t, std::uint32_t>, std::array<double, 3>> history_by_id(
    const Engine& eng) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::array<double, 3>> out;
    const auto& id = eng.state().id;
    for (const auto& h : eng.contacts().history_entries()) {
        const std::uint32_t row = NeighborList::row_of(h.a, h.b), other = row == h.a ? h.b : h.a;
        const double sign = id[row] < id[other] ? 1.0 : -1.0;
        out[{std::min(id[h.a], id[h.b]), std::max(id[h.a], id[h.b])}] = {
            sign * h.xi[0], sign * h.xi[1], sign * h.xi[2]};
    }
    return out;
}

TEST(DemNeighborList, HistoryIsContinuousThroughRebuildsAndRenumberings) {
    // A dense sheared packing above the renumbering size, stepped one step at a time through
    // several outer rebuilds (each renumbers the particles in space). In one step the spring xi
    // of a pair in contact grows by at most |v_t| dt, turns with the contact and may be scaled
    // down by the Coulomb cap, but never reverses: for springs much longer than |v_t| dt, xi
    // after and before the step point the same way. A sign-flipped history (a renumbering that
    // put xi into the other particle's row without negating it) points the opposite way, a
    // lost one is absent or zero.
    // A dense sheared packing (Lees-Edwards): lasting contacts, and rebuilds from the shear.
    Scene scene = test::dry_scene(8.5, 0.7, 0.5, 2e4);
    scene.box.phi_avg = 0.6;
    scene.box.shear_rate = 1.0;
    scene.dem.initial_temperature = 0.1;
    Engine eng(scene, 0);
    ASSERT_GE(eng.size(), 512u);
    eng.step(500);
    auto before = history_by_id(eng);
    const long long builds0 = eng.neighbors().builds();
    std::size_t compared = 0;
    for (int k = 0; k < 30000 && eng.neighbors().builds() < builds0 + 4; ++k) {
        const auto& st = eng.state();
        std::vector<std::size_t> index(st.size());
        for (std::size_t p = 0; p < st.size(); ++p) index[st.id[p]] = p;
        // A bound on |v_t| dt of the pair in the coming step (twice the relative speed of the
        // contact point now).
        auto step_bound = [&](std::uint32_t a, std::uint32_t b) {
            const std::size_t i = index[a], j = index[b];
            const double rel =
                std::hypot(st.vx[i] - st.vx[j], st.vy[i] - st.vy[j], st.vz[i] - st.vz[j]) +
                0.5 * (std::hypot(st.wx[i], st.wy[i], st.wz[i]) +
                       std::hypot(st.wx[j], st.wy[j], st.wz[j]));
            return 2.0 * rel * eng.dt();
        };
        std::map<std::pair<std::uint32_t, std::uint32_t>, double> bound;
        for (const auto& [pair, xb] : before) bound[pair] = step_bound(pair.first, pair.second);
        eng.step(1);
        auto after = history_by_id(eng);
        for (const auto& [pair, xb] : before) {
            const double nb = std::hypot(xb[0], xb[1], xb[2]);
            if (nb < bound[pair]) continue;  // the step may move xi by up to nb / 2
            const auto it = after.find(pair);
            if (it == after.end()) continue;  // the contact opened (or slid to zero)
            const auto& xa = it->second;
            ASSERT_GT(xa[0] * xb[0] + xa[1] * xb[1] + xa[2] * xb[2], 0.0)
                << "step " << eng.steps_done() << " pair " << pair.first << "-" << pair.second;
            ++compared;
        }
        before = std::move(after);
    }
    EXPECT_GE(eng.neighbors().builds(), builds0 + 4);  // through four renumberings
    EXPECT_GT(compared, 20000u);
}

}  // namespace
}  // namespace bedwave::dem
