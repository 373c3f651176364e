// The standard errors of the comparison numbers (compare/replica_errors.hpp): the generic replica
// errors over summary trees on hand-made trees with hand-computed sems, the per-point sems matched
// by profile index, the replica reader (/dem/bootstrap), and compare_errors() end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <unistd.h>

#include "compare/analysis.hpp"
#include "compare/profiles.hpp"
#include "compare/replica_errors.hpp"
#include "core/h5.hpp"
#include "core/json.hpp"
#include "tests/unit/compare_synthetic.hpp"

using namespace bedwave;
using namespace bedwave::compare;

namespace {

json::Value parse(const char* s) {
    return json::parse(s);
}

}  // namespace

// R = 4 bootstrap replicas, sem = sd over them (n - 1). "a": 1, 2, 3, 4 -> mean 2.5,
// Sum (f - mean)^2 = 5, sem^2 = 5/3. "arr": elementwise, [0] 0, 0, 1, 1 -> sem^2 = 1/3;
// [1] 1, 3, 1, 3 -> 4/3.
TEST(CompareReplicaErrors, SemTreeByHand) {
    const json::Value full = parse(R"({
        "a": 2.5, "b": {"c": 2, "name": "text", "flag": true},
        "arr": [0.5, 2.0], "missing_in_one": 3.0, "nan_in_one": 1.0,
        "fit": {"converged": true, "p": 1.0}, "failed_in_one": {"converged": true, "p": 1.0},
        "only_text": {"s": "x"}})");
    std::vector<json::Value> reps;
    const double a[] = {1, 2, 3, 4}, a0[] = {0, 0, 1, 1}, a1[] = {1, 3, 1, 3};
    for (int j = 0; j < 4; ++j) {
        json::Value r = json::Value::object();
        r["a"] = a[j];
        r["b"]["c"] = 2;
        r["b"]["name"] = "other";
        r["b"]["flag"] = false;
        r["arr"] = json::Value::array({a0[j], a1[j]});
        if (j != 2) r["missing_in_one"] = 3.0 + j;
        r["nan_in_one"] = j == 1 ? std::nan("") : 1.0 + j;
        r["fit"]["converged"] = true;
        r["fit"]["p"] = 1.0 + 0.5 * j;
        r["failed_in_one"]["converged"] = j != 3;
        r["failed_in_one"]["p"] = 1.0 + j;
        r["only_text"]["s"] = "y";
        reps.push_back(r);
    }
    const json::Value sem = replica_sem_tree(full, reps, 2.0);
    EXPECT_DOUBLE_EQ(sem.at("a").get<double>(), 2.0 * std::sqrt(5.0 / 3.0));
    EXPECT_DOUBLE_EQ(sem.at("b").at("c").get<double>(), 0.0);
    EXPECT_FALSE(sem.at("b").contains("name"));  // strings and booleans have no error
    EXPECT_FALSE(sem.at("b").contains("flag"));
    EXPECT_FALSE(sem.contains("only_text"));
    ASSERT_EQ(sem.at("arr").size(), 2u);
    EXPECT_DOUBLE_EQ(sem.at("arr")[0].get<double>(), 2.0 * std::sqrt(1.0 / 3.0));
    EXPECT_DOUBLE_EQ(sem.at("arr")[1].get<double>(), 2.0 * std::sqrt(4.0 / 3.0));
    EXPECT_TRUE(sem.at("missing_in_one").is_null());
    EXPECT_TRUE(sem.at("nan_in_one").is_null());
    // p = 1, 1.5, 2, 2.5: Sum (f - mean)^2 = 1.25, sem^2 = 1.25/3.
    EXPECT_DOUBLE_EQ(sem.at("fit").at("p").get<double>(), 2.0 * std::sqrt(1.25 / 3.0));
    EXPECT_TRUE(sem.at("failed_in_one").at("p").is_null());
    // An array of another length in a replica: its elements have no error.
    reps[0]["arr"] = json::Value::array({0.0});
    EXPECT_TRUE(replica_sem_tree(full, reps).at("arr")[0].is_null());
    // One replica: no error.
    EXPECT_TRUE(replica_sem_tree(full, {reps[1]}).at("a").is_null());
}

// Per point, replicas are matched by profile index; a point off the branch in one replica has
// no error.
TEST(CompareReplicaErrors, PointsMatchedByProfileIndex) {
    const std::vector<std::size_t> index = {4, 7, 9};
    const std::vector<double> r0 = {1.0, 10.0, 5.0}, r1 = {3.0, 5.0}, r2 = {12.0, 2.0, 5.0};
    // r1 has points 7 and 4 (other order) but not 9; r2 has 9, 7, 4.
    const std::vector<std::vector<std::size_t>> ri = {{4, 7, 9}, {7, 4}, {9, 7, 4}};
    const auto s = replica_sem_points(index, ri, {&r0, &r1, &r2}, 1.0);
    ASSERT_EQ(s.size(), 3u);
    // Point 4: 1, 5, 5 -> mean 11/3, Sum (f - mean)^2 = 64/9 + 2 * 16/9 = 96/9, over n - 1 = 2.
    EXPECT_DOUBLE_EQ(s[0], std::sqrt(96.0 / 9.0 / 2.0));
    // Point 7: 10, 3, 2 -> mean 5, Sum = 25 + 4 + 9 = 38.
    EXPECT_DOUBLE_EQ(s[1], std::sqrt(38.0 / 2.0));
    EXPECT_TRUE(std::isnan(s[2]));
}

// /dem/bootstrap as the dem stage writes it reads back as B profiles with the full profile's
// spreads; with every replica equal to the full profile every sem is 0 (or null) and the sem
// tree has the shape of the summary.
TEST(CompareReplicaErrors, ReplicasFromResultsAndCompareErrors) {
    test::Synthetic syn;
    syn.n = 48;
    syn.T_ratio_comp = 1.5;
    const DemProfiles s = syn.build();
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("bedwave_compare_jk_" + std::to_string(::getpid()) + ".h5"))
                                 .string();
    const std::size_t B = 3, n = s.size();
    {
        H5Out out(path);
        test::write_profile_means(out, s);
        const std::string b = "/dem/profiles/";
        const std::vector<int> br = test::branch_labels(s);
        for (const auto& [name, fld] : test::profile_fields(s)) {
            std::vector<double> sd(n, 0.01), rows;
            out.write(b + std::string(name) + "_std", sd);
            for (std::size_t j = 0; j < B; ++j)
                rows.insert(rows.end(), fld->mean.begin(), fld->mean.end());
            out.write_2d(std::string("/dem/bootstrap/") + name, rows, B, n);
        }
        std::vector<double> brr;
        for (std::size_t j = 0; j < B; ++j)
            for (int x : br) brr.push_back(x);
        out.write_2d("/dem/bootstrap/branch", brr, B, n);
        out.set_attribute("/dem/bootstrap", "variance_correction", 1.44);
    }
    const auto reps = read_dem_replicas(path);
    ASSERT_EQ(reps.size(), B);
    EXPECT_DOUBLE_EQ(read_replica_variance_correction(path), 1.44);
    EXPECT_EQ(reps[1].phi.mean, s.phi.mean);
    EXPECT_EQ(reps[1].phi.std, std::vector<double>(n, 0.01));
    EXPECT_EQ(reps[2].branch.size(), n);

    CompareOptions opt;
    opt.g0_models = {"carnahan-starling"};
    const DemProfiles full = read_dem_profiles(path);
    const CompareResult res = analyse(full, opt);
    const json::Value sum = compare_summary(res);
    const CompareErrors e = compare_errors(sum, reps, opt, 1.44);
    EXPECT_EQ(e.blocks, B);
    EXPECT_EQ(e.failed_replicas, 0u);
    EXPECT_DOUBLE_EQ(e.variance_correction, 1.44);
    const json::Value* med = json::find_path(e.sem, "branches.compaction.median_mu_s_over_sqrtT");
    ASSERT_NE(med, nullptr);
    EXPECT_NEAR(med->get<double>(), 0.0, 1e-12);
    const json::Value* p = json::find_path(
        e.sem, "branches.dilation.g0_models.carnahan-starling.pressure.median_abs_rel_error");
    ASSERT_NE(p, nullptr);
    EXPECT_NEAR(p->get<double>(), 0.0, 1e-12);
    EXPECT_FALSE(json::find_path(e.sem, "labels_recomputed"));  // a boolean: no error
    std::filesystem::remove(path);
}
