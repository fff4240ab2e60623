// Device faults and the laser under people who move (issue #10): the fault-injection wrappers do
// what their plan says, the engine's device guard retries and reports, and enforce_laser switches
// the laser off when a zone reaches a beam that stands still.
#if __has_include("ldv/sim/sim_devices.h")
#include <gtest/gtest.h>

#include <cmath>

#include "ldv/control/device_guard.h"
#include "ldv/control/interlock.h"
#include "ldv/devices/fault_injection.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/truth.h"
#include "ldv/sim/world.h"

namespace ldv::control {
namespace {

struct Rig {
  std::shared_ptr<Clock> clock = make_clock(true);
  std::shared_ptr<sim::World> world;
  DeviceSet sim;
  Rig() { sim = sim::make_sim_devices_from_scene(sim::scene_path("corridor"), clock, 3, &world); }
};

TEST(FaultInjection, TimeoutIsRetriedAndRecoveredByTheGuard) {
  Rig r;
  auto inj = std::make_shared<FaultInjector>(
      r.clock, std::vector<FaultEvent>{{1.0, 1.0, FaultDevice::ptu, FaultKind::timeout}});
  auto stats = std::make_shared<DeviceGuardStats>();
  int reports = 0;
  const DeviceSet d = guard_devices(
      with_faults(r.sim, inj), {}, [&](const std::string&, const std::string&) { ++reports; },
      stats);
  ASSERT_TRUE(r.clock->sleep_until(1.0));
  // 1.0: timeout (0.5 s), retry at 1.55: timeout, retry at 2.15: answers.
  const auto p = d.ptu->position();
  ASSERT_TRUE(p.ok()) << p.status().to_string();
  EXPECT_GT(r.clock->now_s(), 2.0);
  EXPECT_EQ(stats->failures.load(), 2);
  EXPECT_EQ(stats->recovered.load(), 1);
  EXPECT_EQ(stats->gave_up.load(), 0);
  EXPECT_EQ(reports, 3);  // two failures and the recovery
  const auto rec = inj->records();
  ASSERT_EQ(rec.size(), 1u);
  EXPECT_EQ(rec[0].calls_affected, 2);
  EXPECT_TRUE(rec[0].recovered());
  EXPECT_GE(rec[0].recovered_s, 2.0);
}

TEST(FaultInjection, DisconnectOutlastingTheRetriesIsGivenUpAndReported) {
  Rig r;
  auto inj = std::make_shared<FaultInjector>(
      r.clock, std::vector<FaultEvent>{{0.0, 10.0, FaultDevice::camera, FaultKind::disconnect}});
  auto stats = std::make_shared<DeviceGuardStats>();
  const DeviceSet d = guard_devices(with_faults(r.sim, inj), {}, {}, stats);
  const auto f = d.camera->grab(1.0);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::disconnected) << f.status().to_string();
  EXPECT_EQ(stats->gave_up.load(), 1);
  EXPECT_EQ(stats->failures.load(), 3);
  EXPECT_NEAR(r.clock->now_s(), 0.05 + 0.1, 1e-9);  // the backoffs, nothing else
  EXPECT_FALSE(inj->records()[0].recovered());
  ASSERT_TRUE(r.clock->sleep_until(10.5));
  ASSERT_TRUE(d.camera->grab(1.0).ok());
  EXPECT_TRUE(inj->records()[0].recovered());
}

TEST(FaultInjection, StuckMotorAcknowledgesAndDoesNotMove) {
  Rig r;
  auto inj = std::make_shared<FaultInjector>(
      r.clock, std::vector<FaultEvent>{{0.0, 5.0, FaultDevice::ptu, FaultKind::stuck_motor},
                                       {0.0, 5.0, FaultDevice::ldv, FaultKind::stuck_motor}});
  const DeviceSet d = with_faults(r.sim, inj);
  const auto before = d.ptu->position();
  ASSERT_TRUE(before.ok());
  const auto step0 = d.ldv->focus_step();
  ASSERT_TRUE(step0.ok());
  EXPECT_TRUE(d.ptu->move_to(before->pan_rad + 0.1, before->tilt_rad).ok());
  EXPECT_TRUE(d.ptu->await_motion(5).ok());
  EXPECT_TRUE(d.ldv->set_focus_step(*step0 + 500).ok());
  const auto after = d.ptu->position();
  ASSERT_TRUE(after.ok());
  EXPECT_NEAR(after->pan_rad, before->pan_rad, 1e-9);
  EXPECT_EQ(*d.ldv->focus_step(), *step0);
}

TEST(FaultInjection, AudioGapZeroesAndCountsTheLostSamples) {
  Rig r;
  auto inj = std::make_shared<FaultInjector>(
      r.clock, std::vector<FaultEvent>{{0.0, 0.05, FaultDevice::velocity, FaultKind::audio_gap}});
  const DeviceSet d = with_faults(r.sim, inj);
  const double rate = d.velocity->sample_rate_hz();
  const auto b = d.velocity->read(std::size_t(0.1 * rate), 1.0);
  ASSERT_TRUE(b.ok()) << b.status().to_string();
  EXPECT_GT(b->dropped_samples, 0u);
  EXPECT_LE(b->dropped_samples, std::size_t(0.05 * rate) + 1);
  EXPECT_EQ(inj->lost_samples(), b->dropped_samples);
  EXPECT_EQ(b->volts.front(), 0.0f);
}

TEST(FaultInjection, RandomPlanHasTheAskedRateAndValidEvents) {
  const auto plan = random_fault_plan(5, 10, 1810, 3);
  // 3 per minute over 30 minutes: 90 expected (Poisson, +- 3 sigma).
  EXPECT_GT(plan.size(), 60u);
  EXPECT_LT(plan.size(), 120u);
  for (const auto& e : plan) {
    EXPECT_GE(e.start_s, 10);
    EXPECT_LT(e.start_s, 1810);
    EXPECT_GT(e.duration_s, 0.1);
    const auto kinds = fault_kinds_for(e.device);
    EXPECT_NE(std::find(kinds.begin(), kinds.end(), e.kind), kinds.end());
  }
}

TEST(Interlock, EnforceLaserSwitchesOffWhenAZoneReachesAStillBeam) {
  Rig r;
  const auto calib = sim::dev_calibration_from_scene(*r.world);
  const sim::Truth truth(r.world);
  ASSERT_TRUE(r.sim.ldv->set_laser(true).ok());
  const sim::CameraView view{0, 0, 0, r.clock->now_s()};
  const sim::SpotTruth spot = truth.spot_now(view);
  ASSERT_TRUE(spot.in_image) << "the beam at rest should image in the wide view";
  SafetyInterlock lock(calib.extrinsics);
  KeepOutZone far_away;
  far_away.rect_px = {spot.pixel.x() + 150, spot.pixel.y() - 20, spot.pixel.x() + 190,
                      spot.pixel.y() + 20};
  far_away.camera.intrinsics = calib.intrinsics.at(0);
  far_away.label = "walker";
  lock.set_persons({far_away});
  EXPECT_TRUE(enforce_laser(*r.sim.ptu, *r.sim.ldv, lock).ok());
  EXPECT_TRUE(*r.sim.ldv->laser_on());
  KeepOutZone on_beam = far_away;
  on_beam.rect_px = {spot.pixel.x() - 15, spot.pixel.y() - 15, spot.pixel.x() + 15,
                     spot.pixel.y() + 15};
  lock.set_persons({on_beam});
  const Status s = enforce_laser(*r.sim.ptu, *r.sim.ldv, lock);
  EXPECT_EQ(s.code(), StatusCode::out_of_range) << s.to_string();
  EXPECT_NE(s.message().find("walker"), std::string::npos) << s.to_string();
  EXPECT_FALSE(*r.sim.ldv->laser_on());
  EXPECT_FALSE(r.world->beam_state_at(r.clock->now_s()).laser_on);
}

}  // namespace
}  // namespace ldv::control
#endif
