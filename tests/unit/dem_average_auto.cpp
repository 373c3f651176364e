// dem.t_average = "auto" (issue 13 item 4): the driver averages at least t_average_min, asks
// the sink at every t_average_check, stops when it says the target is met, and otherwise stops
// at t_average_max and says so. The WaveObserver's own judgement is tested with a target no
// run can meet. And the scene keys: "auto" reads and writes back.
#include <gtest/gtest.h>

#include <vector>

#include "core/errors.hpp"
#include "core/scene.hpp"
#include "dem/observers.hpp"
#include "dem/run.hpp"

namespace {

using namespace bedwave;
using namespace bedwave::dem;

// Says "target met" at its `yes_at`-th question.
class CountingSink : public SnapshotSink {
  public:
    explicit CountingSink(int yes_at) : yes_at_(yes_at) {}
    bool wants_pair_forces() const override { return false; }
    void on_snapshot(Phase phase, double, const ParticleState&, const BoxGeometry&,
                     const std::vector<PairForce>*) override {
        if (phase == Phase::Average) ++averaged;
    }
    bool spinup_complete(double) override { return false; }
    bool averaging_complete(double) override { return ++asked >= yes_at_; }
    std::vector<std::uint8_t> save_state() const override { return {}; }
    void restore_state(const std::vector<std::uint8_t>&) override {}
    int averaged = 0, asked = 0;

  private:
    int yes_at_;
};

Scene small_scene() {
    Scene s = parse_scene_string(R"([scene]
name = "auto-average"
stages = ["dem"]
[box]
size = [5.0, 5.0, 5.0]
phi_avg = 0.3
[gas]
enabled = false
[dem]
dt_factor = 0.1
t_spinup = 0.0
t_average = "auto"
t_average_min = 0.2
t_average_check = 0.1
t_average_max = 1.0
snapshot_interval = 0.05
threads = 1
)",
                                 {}, "auto.toml");
    return s;
}

}  // namespace

TEST(DemAverageAuto, SceneKeysReadAndWriteBack) {
    const Scene s = small_scene();
    EXPECT_TRUE(s.dem.t_average_auto);
    EXPECT_EQ(s.dem.t_average, 1.0);  // the upper bound of the run
    const Scene again = parse_scene_string(write_scene_toml(s), {}, "again.toml");
    EXPECT_TRUE(again.dem.t_average_auto);
    EXPECT_EQ(again.dem.t_average_min, 0.2);
    EXPECT_THROW(
        (void)parse_scene_string(write_scene_toml(s), {{"dem.t_average_min", "5.0"}}, "bad.toml"),
        InputError);  // min above max
}

TEST(DemAverageAuto, StopsAtTheFirstCheckWhereTheSinkSaysSo) {
    const Scene s = small_scene();
    CountingSink sink(3);  // yes at the third question: 0.2, 0.3, 0.4
    DemRunIo io;
    io.quiet = true;
    const DemRunResult r = run_dem(s, io, &sink);
    EXPECT_TRUE(r.completed);
    EXPECT_TRUE(r.target_reached);
    EXPECT_EQ(sink.asked, 3);
    EXPECT_EQ(sink.averaged, 8);               // 0.4 / 0.05
    EXPECT_NEAR(r.t_average_used, 0.4, 1e-3);  // snapshots fall on whole steps
}

TEST(DemAverageAuto, StopsAtTheMaximumWhenTheTargetIsNeverMet) {
    const Scene s = small_scene();
    CountingSink sink(1000);
    DemRunIo io;
    io.quiet = true;
    const DemRunResult r = run_dem(s, io, &sink);
    EXPECT_TRUE(r.completed);
    EXPECT_FALSE(r.target_reached);
    EXPECT_EQ(sink.averaged, 20);  // 1.0 / 0.05
    EXPECT_EQ(sink.asked, 8);      // at 0.2, 0.3, ..., 0.9 (1.0 ends the run)
    // The real observer: a target of 1e-9 is never met (and a box without gas has no wave).
    Scene strict = s;
    strict.dem.target_error = 1e-9;
    WaveObserver obs(strict, 0);
    const DemRunResult r2 = run_dem(strict, io, &obs);
    EXPECT_FALSE(r2.target_reached);
    EXPECT_NEAR(r2.t_average_used, 1.0, 1e-3);
}
