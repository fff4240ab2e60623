// The focus strategies on the simulated LDV (devices/sim), fixed seeds: device time and commands
// are charged whatever path a strategy takes, and our fast strategy lands on the truth sweep's
// best step on retro tape and on an untreated wall.
#if __has_include("ldv/sim/sim_ldv.h")
#include <gtest/gtest.h>

#include <cmath>

#include "../sim/test_ldv_support.h"
#include "ldv/control/focus.h"

namespace ldv::control {
namespace {

using sim::test::make_rig;
using sim::test::point;
using sim::test::target_centre;

struct SweepBest {
  int step = 0;
  double level = 0;
};

// Truth sweep (the vibrometer's own seed, no read noise) over +-150 steps of the true best.
SweepBest truth_sweep(const Vibrometer& ldv) {
  const auto t = sim::ldv_truth(ldv);
  SweepBest b;
  if (!t || !t->hit.hit) return b;
  const int c = static_cast<int>(std::lround(t->best_focus_step));
  for (int s = c - 150; s <= c + 150; ++s) {
    const double l = sim::ldv_truth_at_step(ldv, s)->true_level;
    if (l > b.level) b = {s, l};
  }
  return b;
}

FocusRequest request_for(const Vibrometer& ldv, double distance_error_m) {
  FocusRequest req;
  req.distance_m = sim::ldv_truth(ldv)->distance_m + distance_error_m;
  req.distance_error_m = 0.01 * *req.distance_m;
  return req;
}

TEST(FocusOnSimLdv, EveryStrategyIsChargedItsDeviceTimeAndCommands) {
  for (int k = 0; k < 3; ++k) {
    auto rig = make_rig(11, false);
    point(rig, target_centre(30, 8));  // untreated wall at 30 m
    auto f = k == 0 ? make_builtin_focuser() : k == 1 ? make_paper_focuser() : make_fast_focuser();
    const double t0 = rig.clock->now_s();
    const auto c0 = rig.ldv->commands_sent();
    FocusRequest req = request_for(*rig.ldv, 0.0);
    if (k == 2) req.distance_m.reset();  // ours without a distance: the device's own sweeps
    const auto out = f->focus(*rig.ldv, *rig.clock, req);
    EXPECT_TRUE(out.status.ok()) << f->name() << ": " << out.status.to_string();
    EXPECT_GT(out.device_time_s, 0.0) << f->name() << " (" << out.path << ")";
    EXPECT_NEAR(out.device_time_s, rig.clock->now_s() - t0, 1e-9) << f->name();
    EXPECT_GT(out.commands, 0u) << f->name();
    EXPECT_EQ(out.commands, rig.ldv->commands_sent() - c0) << f->name();
  }
}

TEST(FocusOnSimLdv, TruthSweepUsesTheVibratorsSeedAndDoesNotDriftWithTime) {
  auto rig = make_rig(5, false);
  point(rig, target_centre(30, 8));
  const int best = static_cast<int>(std::lround(sim::ldv_truth(*rig.ldv)->best_focus_step));
  ASSERT_TRUE(rig.ldv->set_focus_step(best).ok());
  const double now_level = sim::ldv_truth(*rig.ldv)->true_level;
  EXPECT_DOUBLE_EQ(sim::ldv_truth_at_step(*rig.ldv, best)->true_level, now_level);
  rig.clock->sleep_for(20.0);  // nothing moves in this scene: the true level stays
  EXPECT_DOUBLE_EQ(sim::ldv_truth(*rig.ldv)->true_level, now_level);
}

TEST(FastFocusOnSimLdv, LandsOnTheTruthSweepsBestOnTapeAndWall) {
  // Without a calibration residual table: eq. 13 with the default law and its +-25 step model
  // error, as on a first focus of a session.
  struct Target {
    double distance_m, pan_deg;
  };
  const Target targets[] = {{10, -20}, {30, -8}, {80, 0}, {30, 8}};
  int cases = 0;
  for (const Target& t : targets) {
    for (int spot = 0; spot < 3; ++spot) {
      auto rig = make_rig(21 + spot, false);
      point(rig,
            target_centre(t.distance_m, t.pan_deg) + Eigen::Vector3d(0.05 * spot, 0.03 * spot, 0));
      const SweepBest sweep = truth_sweep(*rig.ldv);
      ASSERT_GT(sweep.level, 5.0) << t.distance_m << " m";
      auto f = make_fast_focuser();
      const auto out = f->focus(*rig.ldv, *rig.clock, request_for(*rig.ldv, 0.1));
      const double level = sim::ldv_truth(*rig.ldv)->true_level;
      EXPECT_TRUE(out.status.ok()) << out.status.to_string();
      EXPECT_LE(std::abs(out.step - sweep.step), 3)
          << t.distance_m << " m spot " << spot << ": step " << out.step << " sweep best "
          << sweep.step << " (" << out.path << ")";
      EXPECT_GE(level, 0.98 * sweep.level)
          << t.distance_m << " m spot " << spot << ": true level " << level << " sweep best "
          << sweep.level << " (" << out.path << ")";
      EXPECT_LT(out.device_time_s, 2.0) << out.path;
      ++cases;
    }
  }
  EXPECT_EQ(cases, 12);
}

TEST(FocusResidualTable, InterpolatesIn1OverDWithAnHonestBound) {
  FocusResidualTable t(2.0);
  EXPECT_FALSE(t.at(30).has_value());
  t.add(10, 20);
  t.add(20, -4);
  t.add(40, 6);
  const auto at10 = t.at(10);
  ASSERT_TRUE(at10.has_value());
  EXPECT_NEAR(at10->residual_steps, 20, 1e-9);
  EXPECT_NEAR(at10->error_steps, 2.0, 1e-9);
  // 1/D half-way between 1/10 and 1/20 is 13.33 m.
  const auto mid = t.at(1.0 / 0.075);
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR(mid->residual_steps, 8.0, 1e-9);
  EXPECT_NEAR(mid->error_steps, 2.0 + 0.5 * 24.0, 1e-9);
  // Beyond the ends: held, with a growing bound.
  const auto near = t.at(5);
  ASSERT_TRUE(near.has_value());
  EXPECT_NEAR(near->residual_steps, 20, 1e-9);
  EXPECT_GT(near->error_steps, 20.0);
}

}  // namespace
}  // namespace ldv::control
#endif
