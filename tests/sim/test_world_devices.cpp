// Simulated PTU and PTZ camera: every action costs its device time on the shared clock, limits
// are refused, positions are quantised, slews are sampled by the world.
#include <gtest/gtest.h>

#include "ldv/sim/sim_camera.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/sim_ptu.h"
#include "test_world_support.h"

namespace ldv::sim {
namespace {

using geom::deg_to_rad;

struct Rig {
  std::shared_ptr<World> world = test::make_world(test::wall_scene_json(10.0));
  std::shared_ptr<FastClock> clock = std::make_shared<FastClock>();
};

TEST(WorldDevices, PtuMoveCostsRoundTripThenSlewAndSettle) {
  Rig r;
  SimPanTiltUnit ptu(r.world, r.clock);
  const PtuParams& p = r.world->scene().ptu;
  const double t0 = r.clock->now_s();
  ASSERT_TRUE(ptu.move_to(deg_to_rad(10.0), 0.0).ok());
  EXPECT_NEAR(r.clock->now_s() - t0, p.serial_round_trip_s, 1e-12);  // returns at once
  const double start = r.clock->now_s();
  // Trapezoid: 10 deg at the default 30 deg/s with 200 deg/s^2.
  const double v = p.default_speed_rad_s, a = p.accel_rad_s2;
  const double dist = ptu.quantise(deg_to_rad(10.0));
  const double slew = dist / v + v / a;
  ASSERT_TRUE(ptu.await_motion().ok());
  EXPECT_NEAR(r.clock->now_s(), start + slew + p.settle_s, 1e-9)
      << "slew " << slew << " settle " << p.settle_s;
  // Mid-slew the world's beam state is between start and target.
  const BeamState mid = r.world->beam_state_at(start + 0.5 * slew);
  EXPECT_TRUE(mid.ptu_moving);
  EXPECT_NEAR(mid.ptu.pan_rad, 0.5 * dist, 1e-9);  // symmetric profile
  const auto pos = ptu.position();
  ASSERT_TRUE(pos.ok());
  EXPECT_NEAR(pos->pan_rad, dist, 1e-12);
}

TEST(WorldDevices, PtuShortMoveIsTriangular) {
  Rig r;
  SimPanTiltUnit ptu(r.world, r.clock);
  const PtuParams& p = r.world->scene().ptu;
  ASSERT_TRUE(ptu.move_to(0.0, deg_to_rad(1.0)).ok());
  const PtuMotion m = ptu.motion();
  const double d = ptu.quantise(deg_to_rad(1.0));
  EXPECT_NEAR(m.arrival_time_s() - m.start_time_s, 2.0 * std::sqrt(d / p.accel_rad_s2), 1e-12);
}

TEST(WorldDevices, PtuRefusesOutOfLimitMovesWithoutMoving) {
  Rig r;
  SimPanTiltUnit ptu(r.world, r.clock);
  const PtuParams& p = r.world->scene().ptu;
  const double t0 = r.clock->now_s();
  const Status s1 = ptu.move_to(p.pan_max_rad + deg_to_rad(1.0), 0.0);
  EXPECT_EQ(s1.code(), StatusCode::out_of_range) << s1.to_string();
  const Status s2 = ptu.move_to(0.0, p.tilt_min_rad - deg_to_rad(0.5));
  EXPECT_EQ(s2.code(), StatusCode::out_of_range) << s2.to_string();
  EXPECT_EQ(ptu.move_to(std::nan(""), 0.0).code(), StatusCode::invalid_argument);
  EXPECT_EQ(ptu.set_speed(p.max_speed_rad_s * 2, p.max_speed_rad_s).code(),
            StatusCode::out_of_range);
  EXPECT_EQ(r.clock->now_s(), t0);  // refused before sending
  EXPECT_EQ(ptu.motion().to.pan_rad, 0.0);
  // A relative move past the limit is refused too.
  ASSERT_TRUE(ptu.move_to(p.pan_max_rad - deg_to_rad(0.5), 0.0).ok());
  EXPECT_EQ(ptu.move_by(deg_to_rad(1.0), 0.0).code(), StatusCode::out_of_range);
  const auto lim = ptu.limits();
  ASSERT_TRUE(lim.ok());
  EXPECT_NEAR(geom::rad_to_deg(lim->pan_resolution_rad), 0.012857, 1e-9);
}

TEST(WorldDevices, PtuPositionsAreQuantisedToCounts) {
  Rig r;
  SimPanTiltUnit ptu(r.world, r.clock);
  const double res = r.world->scene().ptu.resolution_rad;
  ASSERT_TRUE(ptu.move_to(0.1234567, -0.0456789).ok());
  ASSERT_TRUE(ptu.await_motion().ok());
  const auto pos = ptu.position();
  ASSERT_TRUE(pos.ok());
  for (double a : {pos->pan_rad, pos->tilt_rad}) {
    const double counts = a / res;
    EXPECT_NEAR(counts, std::round(counts), 1e-6) << a;
  }
  EXPECT_NEAR(pos->pan_rad, 0.1234567, 0.5 * res + 1e-12);
  // The beam the world traces is the quantised one.
  EXPECT_NEAR(r.world->beam_state_at(r.clock->now_s()).ptu.pan_rad, pos->pan_rad, 1e-12);
}

TEST(WorldDevices, PtuAwaitTimesOutAndHaltStops) {
  Rig r;
  SimPanTiltUnit ptu(r.world, r.clock);
  ASSERT_TRUE(ptu.move_to(deg_to_rad(120.0), 0.0).ok());
  const Status s = ptu.await_motion(0.5);
  EXPECT_EQ(s.code(), StatusCode::timeout) << s.to_string();
  ASSERT_TRUE(ptu.halt().ok());
  const double stopped = ptu.motion().to.pan_rad;
  EXPECT_GT(stopped, 0.0);
  EXPECT_LT(stopped, deg_to_rad(120.0));
  r.clock->sleep_for(1.0);
  EXPECT_NEAR(r.world->beam_state_at(r.clock->now_s()).ptu.pan_rad, stopped, 1e-12);
}

TEST(WorldDevices, CameraFramesFollowTheFramePeriod) {
  Rig r;
  SimPtzCamera cam(r.world, r.clock, 1);
  const double period = r.world->scene().ptz.frame_period_s;
  r.clock->sleep_for(0.01);
  auto f1 = cam.grab();
  ASSERT_TRUE(f1.ok());
  EXPECT_NEAR(f1->device_time_s, period, 1e-12);
  EXPECT_NEAR(r.clock->now_s(), period, 1e-12);
  auto f2 = cam.grab();
  ASSERT_TRUE(f2.ok());
  EXPECT_NEAR(f2->device_time_s - f1->device_time_s, period, 1e-12);
  EXPECT_EQ(f2->sequence, f1->sequence + 1);
  EXPECT_EQ(f1->image_bgr.cols, 640);
  EXPECT_EQ(f1->image_bgr.rows, 480);
  EXPECT_EQ(f1->image_bgr.type(), CV_8UC3);
  EXPECT_EQ(cam.grab(0.001).status().code(), StatusCode::timeout);
}

TEST(WorldDevices, CameraMovesAndZoomCostTravelTime) {
  Rig r;
  SimPtzCamera cam(r.world, r.clock, 1);
  const PtzParams& p = r.world->scene().ptz;
  double t0 = r.clock->now_s();
  ASSERT_TRUE(cam.move_to(deg_to_rad(20.0), deg_to_rad(-9.0)).ok());
  EXPECT_NEAR(r.clock->now_s() - t0,
              p.serial_round_trip_s + std::max(deg_to_rad(20.0) / p.pan_speed_rad_s,
                                               deg_to_rad(9.0) / p.tilt_speed_rad_s),
              1e-12);
  t0 = r.clock->now_s();
  ASSERT_TRUE(cam.set_zoom(p.zoom_max).ok());
  EXPECT_NEAR(r.clock->now_s() - t0, p.serial_round_trip_s + p.zoom_full_travel_s, 1e-12);
  t0 = r.clock->now_s();
  const auto pos = cam.position();
  ASSERT_TRUE(pos.ok());
  EXPECT_NEAR(r.clock->now_s() - t0, 2 * p.serial_round_trip_s, 1e-12);
  EXPECT_EQ(pos->zoom_position, p.zoom_max);
  EXPECT_NEAR(pos->pan_rad, deg_to_rad(20.0), 1e-12);
  EXPECT_EQ(cam.set_zoom(p.zoom_max + 1).code(), StatusCode::out_of_range);
  EXPECT_EQ(cam.move_to(deg_to_rad(200.0), 0.0).code(), StatusCode::out_of_range);
}

// start_zoom returns after the command's round trip; the lens travels while other devices work,
// a position read half-way reports the zoom of that instant, and await_zoom ends at the arrival.
TEST(WorldDevices, CameraZoomStartsWithoutWaitingAndAwaitEndsOnArrival) {
  Rig r;
  SimPtzCamera cam(r.world, r.clock, 1);
  const PtzParams& p = r.world->scene().ptz;
  const double t0 = r.clock->now_s();
  ASSERT_TRUE(cam.start_zoom(p.zoom_max / 2).ok());
  EXPECT_NEAR(r.clock->now_s() - t0, p.serial_round_trip_s, 1e-12);
  const double arrival = t0 + p.serial_round_trip_s + 0.5 * p.zoom_full_travel_s;
  r.clock->sleep_until(t0 + p.serial_round_trip_s + 0.25 * p.zoom_full_travel_s);
  const auto mid = cam.position();  // costs two round trips, read at their end
  ASSERT_TRUE(mid.ok());
  const double travelled = (r.clock->now_s() - t0 - p.serial_round_trip_s) / p.zoom_full_travel_s;
  EXPECT_NEAR(mid->zoom_position, travelled * p.zoom_max, 1.0);
  ASSERT_TRUE(cam.await_zoom().ok());
  EXPECT_NEAR(r.clock->now_s(), arrival, 1e-9);
  EXPECT_EQ(cam.position()->zoom_position, p.zoom_max / 2);
  // Waiting again has nothing to wait for; a wait shorter than the travel times out.
  const double t1 = r.clock->now_s();
  ASSERT_TRUE(cam.await_zoom().ok());
  EXPECT_NEAR(r.clock->now_s(), t1, 1e-12);
  ASSERT_TRUE(cam.start_zoom(0).ok());
  EXPECT_EQ(cam.await_zoom(0.1).code(), StatusCode::timeout);
  ASSERT_TRUE(cam.await_zoom().ok());
  EXPECT_EQ(cam.position()->zoom_position, 0);
  EXPECT_EQ(cam.start_zoom(-1).code(), StatusCode::out_of_range);
}

TEST(WorldDevices, DeviceSetIsDeterministicForASeed) {
  auto run = [](std::uint64_t seed) {
    auto world = std::make_shared<World>(load_scene(scene_path("corridor")), seed);
    auto clock = std::make_shared<FastClock>();
    DeviceSet d = make_sim_devices(world, clock, seed);
    EXPECT_TRUE(d.camera && d.ptu && d.clock);
    EXPECT_TRUE(d.ptu->move_to(deg_to_rad(1.0), deg_to_rad(-0.5)).ok());
    EXPECT_TRUE(d.ptu->await_motion().ok());
    auto f = d.camera->grab();
    EXPECT_TRUE(f.ok());
    return std::make_pair(f->image_bgr.clone(), clock->now_s());
  };
  const auto a = run(5), b = run(5), c = run(6);
  EXPECT_EQ(cv::norm(a.first, b.first, cv::NORM_L1), 0.0);
  EXPECT_EQ(a.second, b.second);
  EXPECT_GT(cv::norm(a.first, c.first, cv::NORM_L1), 0.0);
}

}  // namespace
}  // namespace ldv::sim
