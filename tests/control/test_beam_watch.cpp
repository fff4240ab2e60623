#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "fake_vibrometer.h"
#include "ldv/control/beam_watch.h"
#include "synthetic_plant.h"

namespace ldv::control {
namespace {

CameraPose camera() {
  CameraPose cam;
  cam.intrinsics.fx_px = cam.intrinsics.fy_px = 3000.0;
  return cam;
}

cv::Mat noisy_wall(unsigned seed) {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(120, 130, 140));
  cv::Mat noise(img.size(), CV_8UC3);
  cv::setRNGSeed(int(seed));
  cv::randn(noise, 0, 3);
  cv::add(img, noise, img);
  return img;
}

TEST(ChangedRegions, APersonIsARegionTheSpotAndTheNoiseAreNot) {
  const cv::Mat reference = noisy_wall(1);
  cv::Mat frame = noisy_wall(2);
  cv::rectangle(frame, cv::Rect(300, 150, 40, 120), cv::Scalar(40, 40, 200), cv::FILLED);
  cv::circle(frame, {100, 100}, 4, cv::Scalar(60, 60, 255), cv::FILLED);  // a laser spot
  const auto regions = changed_regions(reference, frame);
  ASSERT_EQ(regions.size(), 1u);
  const cv::Rect r = regions.front();
  // The box, grown by the dilation that joins a person's parts (4 px each side).
  EXPECT_NEAR(r.x, 296, 1);
  EXPECT_NEAR(r.y, 146, 1);
  EXPECT_NEAR(r.width, 48, 2);
  EXPECT_NEAR(r.height, 128, 2);
  EXPECT_TRUE(changed_regions(reference, noisy_wall(3)).empty());
}

TEST(ChangedRegions, MismatchedFramesGiveNothing) {
  EXPECT_TRUE(changed_regions(noisy_wall(1), cv::Mat(240, 320, CV_8UC3)).empty());
  EXPECT_TRUE(changed_regions(cv::Mat(), noisy_wall(1)).empty());
}

TEST(ChangedRegions, ZoneHasAWalkingMarginAndAFarBoundFromItsHeight) {
  const KeepOutZone z = zone_for_changed_region({300, 150, 40, 120}, camera());
  // Sideways room for a quarter of the person's height, up and down only the outline.
  EXPECT_DOUBLE_EQ(z.rect_px.x0_px, 300 - (0.25 * 120 + 4));
  EXPECT_DOUBLE_EQ(z.rect_px.x1_px, 340 + (0.25 * 120 + 4));
  EXPECT_DOUBLE_EQ(z.rect_px.y1_px, 270 + 4);
  // 120 px tall at f = 3000 px: no person (2.3 m at most with the box error) is beyond 57.5 m.
  EXPECT_DOUBLE_EQ(z.far_m, 2.3 * 3000 / 120);
  EXPECT_EQ(z.near_m, 0.0);
}

TEST(ChangedRegions, HeadRoomReachesUpByAFractionOfTheRegion) {
  BeamWatchParams params;
  params.head_fraction = 0.3;
  const KeepOutZone plain = zone_for_changed_region({300, 150, 40, 120}, camera(), params);
  const KeepOutZone roomy = zone_for_changed_region({300, 150, 40, 120}, camera(), params, true);
  EXPECT_DOUBLE_EQ(plain.rect_px.y0_px, 150 - 4);
  EXPECT_DOUBLE_EQ(roomy.rect_px.y0_px, 150 - 4 - 0.3 * 120);
  // Only upwards: the sides, the bottom and the range bounds are the same.
  EXPECT_DOUBLE_EQ(roomy.rect_px.x0_px, plain.rect_px.x0_px);
  EXPECT_DOUBLE_EQ(roomy.rect_px.x1_px, plain.rect_px.x1_px);
  EXPECT_DOUBLE_EQ(roomy.rect_px.y1_px, plain.rect_px.y1_px);
  EXPECT_DOUBLE_EQ(roomy.far_m, plain.far_m);
}

TEST(ChangedRegions, ARegionCutByASideGoesOnPastItAndUp) {
  const KeepOutZone inside = zone_for_changed_region({300, 150, 40, 120}, camera());
  const KeepOutZone left = zone_for_changed_region({0, 150, 40, 120}, camera());
  const int width = camera().intrinsics.width_px;
  const KeepOutZone right = zone_for_changed_region({width - 40, 150, 40, 120}, camera());
  EXPECT_GT(inside.rect_px.x0_px, -100.0);
  EXPECT_LT(left.rect_px.x0_px, -1e4);
  EXPECT_LT(left.rect_px.y0_px, -1e4);
  EXPECT_DOUBLE_EQ(left.rect_px.x1_px, 40 + (0.25 * 120 + 4));
  EXPECT_GT(right.rect_px.x1_px, width + 1e4);
  EXPECT_LT(right.rect_px.y0_px, -1e4);
  // Down, the zone ends where the region does; in range, as any region of that height.
  EXPECT_DOUBLE_EQ(left.rect_px.y1_px, inside.rect_px.y1_px);
  EXPECT_DOUBLE_EQ(left.far_m, inside.far_m);
}

TEST(HeadZones, TheBodyBelowAHeadIsKeptOutAndNoFartherThanTheHeadAllows) {
  const cv::Rect head{300, 100, 10, 14};
  const KeepOutZone z = zone_for_head(head, camera());
  EXPECT_EQ(z.label, "head");
  // Shoulders and walking room: 1.5 of the blob's larger side plus a quarter of 8.5 of it.
  const double half = 1.5 * 14 + 0.25 * 8.5 * 14 + 4;
  EXPECT_DOUBLE_EQ(z.rect_px.x0_px, 305 - half);
  EXPECT_DOUBLE_EQ(z.rect_px.x1_px, 305 + half);
  EXPECT_DOUBLE_EQ(z.rect_px.y0_px, 100 - 0.5 * 14 - 4);
  EXPECT_DOUBLE_EQ(z.rect_px.y1_px, 100 + 12 * 14 + 4);  // a person's height below the head
  // A head 10 px wide at f = 3000 px is no farther than a 0.3 m head would be.
  EXPECT_DOUBLE_EQ(z.far_m, 0.3 * 3000 / 10);
  EXPECT_EQ(z.near_m, 0.0);
}

class BeamWatchTest : public ::testing::Test {
 protected:
  geom::RigExtrinsics rig = test::nominal_rig();
  std::shared_ptr<FastClock> clock = std::make_shared<FastClock>();
  test::SyntheticPlant plant{clock, rig, camera(), {{30.0, -3.0, 3.0, -6.0, 6.0}}, 1};
  std::shared_ptr<test::FakeVibrometer> ldv =
      std::make_shared<test::FakeVibrometer>(clock, test::FakeCurve{});
  SafetyInterlock interlock{rig};

  geom::PanTilt aim_at(Eigen::Vector2d px) {
    const auto p = plant.seen_at(px);
    EXPECT_TRUE(p.has_value());
    return geom::point_beam_at(rig, *p)->ptu;
  }
  DeviceSet devices() {
    DeviceSet d;
    d.clock = clock;
    d.ldv = ldv;
    return d;
  }
};

TEST_F(BeamWatchTest, LaserGoesOffWhenSomebodyWalksIntoTheBeamAndBackOnWhenClear) {
  BeamWatch watch(devices(), interlock);
  const cv::Mat reference = noisy_wall(1);
  watch.start(reference, camera(), {});
  watch.set_beam(aim_at({450, 240}));
  ASSERT_TRUE(ldv->set_laser(true).ok());

  cv::Mat far_away = noisy_wall(2);  // somebody walking, well left of the beam
  cv::rectangle(far_away, cv::Rect(100, 150, 40, 120), cv::Scalar(40, 40, 200), cv::FILLED);
  watch.look(far_away);
  EXPECT_FALSE(watch.beam_blocked());
  EXPECT_TRUE(*ldv->laser_on());
  EXPECT_EQ(interlock.person_zones().size(), 1u);

  cv::Mat in_beam = noisy_wall(3);  // the same person reaching the beam
  cv::rectangle(in_beam, cv::Rect(430, 150, 40, 120), cv::Scalar(40, 40, 200), cv::FILLED);
  watch.look(in_beam);
  EXPECT_TRUE(watch.beam_blocked());
  EXPECT_FALSE(*ldv->laser_on());

  watch.look(noisy_wall(4));  // gone again
  EXPECT_FALSE(watch.beam_blocked());
  EXPECT_TRUE(*ldv->laser_on());
  EXPECT_TRUE(interlock.person_zones().empty());
  EXPECT_EQ(watch.looks(), 3);
}

TEST_F(BeamWatchTest, FixedAndTrackedZonesHoldWithoutChange) {
  BeamWatch watch(devices(), interlock);
  KeepOutZone followed{{430, 150, 470, 270}, camera(), 60.0, "person"};
  watch.start(noisy_wall(1), camera(), {followed});
  watch.set_beam(aim_at({450, 240}));
  ASSERT_TRUE(ldv->set_laser(true).ok());
  watch.look(noisy_wall(2));
  EXPECT_TRUE(watch.beam_blocked());
  EXPECT_FALSE(*ldv->laser_on());
  EXPECT_EQ(interlock.person_zones().size(), 1u);
}

// A change nobody's zone explains (a crosser seen from the chest down) keeps a head's room above
// it; the followed person moving inside their zone does not, as their box holds their head.
TEST_F(BeamWatchTest, HeadRoomAboveAChangeOnlyWhereNoPersonZoneExplainsIt) {
  BeamWatchParams params;
  params.head_fraction = 0.3;
  cv::Mat moved = noisy_wall(2);
  cv::rectangle(moved, cv::Rect(430, 250, 40, 120), cv::Scalar(40, 40, 200), cv::FILLED);
  const geom::PanTilt above = aim_at({450, 225});  // 25 px above the change, within 0.3 x 128

  BeamWatch unexplained(devices(), interlock, params);
  unexplained.start(noisy_wall(1), camera(), {});
  unexplained.set_beam(above);
  unexplained.look(moved);
  EXPECT_TRUE(unexplained.beam_blocked());

  // The followed person's zone: their box (head included) from 200 px down, at 40-60 m.
  KeepOutZone followed{{420, 240, 480, 380}, camera(), 60.0, "person", 40.0};
  BeamWatch explained(devices(), interlock, params);
  explained.start(noisy_wall(1), camera(), {followed});
  explained.set_beam(above);
  explained.look(moved);
  EXPECT_FALSE(explained.beam_blocked());
}

// A change all inside a detected person's zone is that person moving, at their range (a beam
// passing in front of them, nearer, is clear of them); the same change with nobody's zone around
// it, or reaching out of it, may be anybody at any nearer range.
TEST_F(BeamWatchTest, AChangeInsideAPersonZoneTakesThatPersonsRange) {
  const auto moving_near_m = [&](const std::vector<KeepOutZone>& fixed, cv::Rect change) {
    cv::Mat moved = noisy_wall(2);
    cv::rectangle(moved, change, cv::Scalar(40, 40, 200), cv::FILLED);
    BeamWatch watch(devices(), interlock);
    watch.start(noisy_wall(1), camera(), fixed);
    watch.look(moved);
    for (const KeepOutZone& z : interlock.person_zones())
      if (z.label == "moving") return z.near_m;
    return -1.0;
  };
  const KeepOutZone followed{{380, 150, 520, 370}, camera(), 60.0, "person", 40.0};
  EXPECT_EQ(moving_near_m({}, {430, 200, 40, 120}), 0.0);
  EXPECT_EQ(moving_near_m({followed}, {430, 200, 40, 120}), 40.0);
  EXPECT_EQ(moving_near_m({followed}, {490, 200, 40, 120}), 0.0);  // reaches out of the zone
}

// Somebody already standing in the reference is no change; found against an empty view, they are
// kept out until the next start, at any look, and the interlock has them at once.
TEST_F(BeamWatchTest, StandingRegionsHoldUntilTheNextStart) {
  BeamWatch watch(devices(), interlock);
  watch.start(noisy_wall(1), camera(), {});
  const geom::PanTilt beam = aim_at({450, 240});
  watch.add_standing({{430, 150, 40, 120}});
  ASSERT_EQ(interlock.person_zones().size(), 1u);
  EXPECT_EQ(interlock.person_zones().front().label, "standing");
  EXPECT_FALSE(interlock.check_pose(beam).ok());
  watch.set_beam(beam);
  watch.look(noisy_wall(2));
  EXPECT_TRUE(watch.beam_blocked());
  EXPECT_FALSE(*ldv->laser_on());
  watch.start(noisy_wall(1), camera(), {});
  watch.look(noisy_wall(3));
  EXPECT_TRUE(interlock.person_zones().empty());
}

// With standing_hold_s, somebody found standing in one view is kept out of the next views too,
// in the view they were found in, until the hold ends.
TEST_F(BeamWatchTest, StandingRegionsOutliveTheNextStartByTheirHold) {
  BeamWatchParams params;
  params.standing_hold_s = 4.0;
  BeamWatch watch(devices(), interlock, params);
  watch.start(noisy_wall(1), camera(), {});
  const geom::PanTilt beam = aim_at({450, 240});
  watch.add_standing({{430, 150, 40, 120}});
  ASSERT_FALSE(interlock.check_pose(beam).ok());
  CameraPose turned = camera();
  turned.pan_rad += 0.02;
  watch.start(noisy_wall(1), turned, {});
  EXPECT_FALSE(interlock.check_pose(beam).ok());  // at once, before any look
  clock->sleep_for(3.0);
  watch.look(noisy_wall(2));
  ASSERT_EQ(interlock.person_zones().size(), 1u);
  EXPECT_EQ(interlock.person_zones().front().label, "standing");
  EXPECT_EQ(interlock.person_zones().front().camera.pan_rad, camera().pan_rad);
  clock->sleep_for(1.5);
  watch.look(noisy_wall(3));
  EXPECT_TRUE(interlock.person_zones().empty());
  EXPECT_TRUE(interlock.check_pose(beam).ok());
}

// A head seen in the reference (somebody who never moved) keeps the beam off the body below it
// until the next start.
TEST_F(BeamWatchTest, HeadsHoldTheirBodiesUntilTheNextStart) {
  BeamWatch watch(devices(), interlock);
  watch.start(noisy_wall(1), camera(), {});
  const geom::PanTilt below_head = aim_at({450, 300});
  EXPECT_TRUE(interlock.check_pose(below_head).ok());
  watch.add_heads({{445, 150, 10, 14}});
  ASSERT_EQ(interlock.person_zones().size(), 1u);
  EXPECT_EQ(interlock.person_zones().front().label, "head");
  EXPECT_FALSE(interlock.check_pose(below_head).ok());
  watch.look(noisy_wall(2));
  EXPECT_FALSE(interlock.check_pose(below_head).ok());
  watch.start(noisy_wall(1), camera(), {});
  watch.look(noisy_wall(3));
  EXPECT_TRUE(interlock.check_pose(below_head).ok());
}

// A head inside a detected person's zone is theirs, and that zone holds them; anywhere else it is
// somebody nobody saw.
TEST_F(BeamWatchTest, AHeadInsideAPersonZoneAddsNoZone) {
  const KeepOutZone followed{{380, 150, 520, 370}, camera(), 60.0, "person", 40.0};
  const auto head_zones = [&](const std::vector<KeepOutZone>& fixed, cv::Rect head) {
    BeamWatch watch(devices(), interlock);
    watch.start(noisy_wall(1), camera(), fixed);
    watch.add_heads({head});
    int n = 0;
    for (const KeepOutZone& z : interlock.person_zones()) n += z.label == "head";
    return n;
  };
  EXPECT_EQ(head_zones({followed}, {440, 160, 10, 14}), 0);
  EXPECT_EQ(head_zones({}, {440, 160, 10, 14}), 1);
  EXPECT_EQ(head_zones({followed}, {100, 160, 10, 14}), 1);
}

// A head on somebody found standing is theirs, and the standing region's zone holds them.
TEST_F(BeamWatchTest, AHeadOnSomebodyFoundStandingAddsNoZone) {
  BeamWatch watch(devices(), interlock);
  watch.start(noisy_wall(1), camera(), {});
  watch.add_standing({{430, 150, 40, 120}});
  watch.add_heads({{445, 150, 10, 14}, {100, 150, 10, 14}});
  std::vector<std::string> labels;
  for (const KeepOutZone& z : interlock.person_zones()) labels.push_back(z.label);
  EXPECT_EQ(labels, (std::vector<std::string>{"standing", "head"}));
  EXPECT_LT(interlock.person_zones().back().rect_px.x1_px, 200.0);
}

TEST_F(BeamWatchTest, TheWatchedVibrometerKeepsTheLaserOffWhileBlocked) {
  BeamWatch watch(devices(), interlock);
  watch.start(noisy_wall(1), camera(), {});
  watch.set_beam(aim_at({450, 240}));
  cv::Mat in_beam = noisy_wall(2);
  cv::rectangle(in_beam, cv::Rect(430, 150, 40, 120), cv::Scalar(40, 40, 200), cv::FILLED);
  watch.look(in_beam);
  ASSERT_TRUE(watch.beam_blocked());
  WatchedVibrometer watched(*ldv, watch);
  EXPECT_EQ(watched.set_laser(true).code(), StatusCode::out_of_range);
  EXPECT_FALSE(*ldv->laser_on());
  EXPECT_TRUE(watched.set_laser(false).ok());
  watch.look(noisy_wall(3));
  EXPECT_TRUE(*ldv->laser_on());
  EXPECT_TRUE(watched.set_laser(true).ok());
}

TEST_F(BeamWatchTest, AFixedStretchIsWatchedWhenThePersonsRangeIsUnknown) {
  // No fixed zone with a range (a person cut by the border has no near bound): the stretch is
  // view_from_m to view_to_m.
  BeamWatchParams params;
  params.require_beam_in_view = true;
  params.view_near_fraction = 0.0;
  params.view_from_m = 12.5;
  params.view_to_m = 40.0;
  BeamWatch watch(devices(), interlock, params);
  watch.start(noisy_wall(1), camera(), {});
  const geom::PanTilt in_view = aim_at({450, 240});
  watch.set_beam(in_view);
  EXPECT_FALSE(watch.hold_if_unwatched());
  watch.set_beam({in_view.pan_rad + 0.1, in_view.tilt_rad});
  EXPECT_TRUE(watch.hold_if_unwatched());
  EXPECT_FALSE(*ldv->laser_on());
  // Without a stretch (no range known, none given) nothing is held.
  BeamWatchParams unset;
  unset.require_beam_in_view = true;
  BeamWatch idle(devices(), interlock, unset);
  idle.start(noisy_wall(1), camera(), {});
  idle.set_beam({in_view.pan_rad + 0.1, in_view.tilt_rad});
  EXPECT_FALSE(idle.hold_if_unwatched());
}

// From 3.5 m the beam to the 30 m wall images far outside this narrow view (the camera sits
// 1.15 m from the mirror): its path is partly unseen. A flash there that finds no spot may be on
// somebody out of view, so no spot search along such a path is made for unseen_miss_hold_s.
TEST_F(BeamWatchTest, AMissAlongAPartlyUnseenPathHoldsSuchSearchesForAWhile) {
  BeamWatchParams params;
  params.unseen_from_m = 3.5;
  params.unseen_miss_hold_s = 10.0;
  BeamWatch watch(devices(), interlock, params);
  watch.start(noisy_wall(1), camera(), {});
  WatchedPlant watched(plant, watch);
  // Past the wall's edge (z 6 m at 30 m) the beam meets nothing: no spot.
  const geom::PanTilt on_wall = aim_at({450, 240});
  const geom::PanTilt past_edge{on_wall.pan_rad, on_wall.tilt_rad + 0.3};
  watched.expect_spot_at_range(30.0);
  ASSERT_TRUE(watched.move_ptu(past_edge, {}).ok());
  EXPECT_TRUE(watch.beam_partly_unseen());
  EXPECT_FALSE(watched.find_spot({}, {}).ok());
  EXPECT_EQ(plant.searches, 1);
  EXPECT_TRUE(watch.unseen_miss_held());
  // Held: neither this pose nor another partly unseen one is searched.
  EXPECT_FALSE(watched.find_spot({}, {}).ok());
  ASSERT_TRUE(watched.move_ptu(on_wall, {}).ok());
  EXPECT_FALSE(watched.find_spot({}, {}).ok());
  EXPECT_EQ(plant.searches, 1);
  // A spot expected within the rig's own space has no unseen stretch: searched.
  watched.expect_spot_at_range(3.0);
  EXPECT_FALSE(watch.beam_partly_unseen());
  EXPECT_TRUE(watched.find_spot({}, {}).ok());
  EXPECT_EQ(plant.searches, 2);
  // After the hold, searched again, and a spot found is no miss.
  clock->sleep_for(10.5);
  watched.expect_spot_at_range(30.0);
  EXPECT_FALSE(watch.unseen_miss_held());
  EXPECT_TRUE(watched.find_spot({}, {}).ok());
  EXPECT_EQ(plant.searches, 3);
  EXPECT_FALSE(watch.unseen_miss_held());
  // Off unless a distance is given.
  BeamWatch plain(devices(), interlock);
  plain.start(noisy_wall(1), camera(), {});
  plain.set_beam(past_edge);
  plain.expect_spot_at_range(30.0);
  EXPECT_FALSE(plain.beam_partly_unseen());
}

TEST_F(BeamWatchTest, LongFocusMovesGoInPiecesWithALookChanceBetween) {
  BeamWatchParams params;
  params.focus_steps_per_look = 500;
  BeamWatch watch(devices(), interlock, params);
  watch.start(noisy_wall(1), camera(), {});
  WatchedVibrometer watched(*ldv, watch);
  // From 1500 to 2700: the start is asked once, then 2000, 2500 and 2700 are set.
  const std::uint64_t before = ldv->commands_sent();
  ASSERT_TRUE(watched.set_focus_step(2700).ok());
  EXPECT_EQ(ldv->commands_sent() - before, 4u);
  EXPECT_EQ(*ldv->focus_step(), 2700);
  // The vibrometer knows where the lens is now: a short move is one command.
  const std::uint64_t after = ldv->commands_sent();
  ASSERT_TRUE(watched.set_focus_step(2400).ok());
  EXPECT_EQ(ldv->commands_sent() - after, 1u);
  // A refused piece is the move's answer, and the lens position is asked again next time.
  EXPECT_EQ(watched.set_focus_step(9000).code(), StatusCode::out_of_range);
}

TEST_F(BeamWatchTest, AnIdleWatchLeavesFocusMovesWhole) {
  BeamWatch idle(devices(), interlock);
  WatchedVibrometer watched(*ldv, idle);
  const std::uint64_t before = ldv->commands_sent();
  ASSERT_TRUE(watched.set_focus_step(100).ok());
  EXPECT_EQ(ldv->commands_sent() - before, 1u);
}

// Records the times a caller sleeps to.
class RecordingClock final : public Clock {
 public:
  explicit RecordingClock(Clock& inner) : inner_(inner) {}
  double now_s() const override { return inner_.now_s(); }
  bool sleep_until(double t_s, std::stop_token stop = {}) override {
    wakes_s.push_back(t_s);
    return inner_.sleep_until(t_s, stop);
  }
  bool is_fast() const override { return inner_.is_fast(); }
  std::vector<double> wakes_s;

 private:
  Clock& inner_;
};

TEST_F(BeamWatchTest, TheWatchedClockSleepsInLookPeriods) {
  BeamWatchParams params;
  params.period_s = 0.15;
  BeamWatch watch(devices(), interlock, params);
  RecordingClock recorded(*clock);
  WatchedClock watched(recorded, watch);
  const double t0 = clock->now_s();
  ASSERT_TRUE(watched.sleep_for(0.5));
  ASSERT_EQ(recorded.wakes_s.size(), 4u);
  EXPECT_NEAR(recorded.wakes_s[0] - t0, 0.15, 1e-9);
  EXPECT_NEAR(recorded.wakes_s[2] - t0, 0.45, 1e-9);
  EXPECT_NEAR(clock->now_s() - t0, 0.5, 1e-9);
  std::stop_source stop;
  stop.request_stop();
  EXPECT_FALSE(watched.sleep_for(1.0, stop.get_token()));
}

TEST_F(BeamWatchTest, ANeverStartedWatchDoesNothing) {
  BeamWatch idle(devices(), interlock);
  idle.tick();
  idle.look(noisy_wall(1));
  EXPECT_EQ(idle.looks(), 0);
  EXPECT_TRUE(*ldv->laser_on());
}

TEST_F(BeamWatchTest, ABeamOutsideTheWatchedViewKeepsTheLaserOff) {
  // The followed person stands 25-40 m away (the wall is at 30 m): a beam whose stretch from
  // half the nearest of those ranges to the farthest images inside the view is watched; turned 0.1
  // rad further it lands outside the image, where nobody walking into it would be seen, and the
  // spot search is refused with the laser off.
  BeamWatchParams params;
  params.require_beam_in_view = true;
  BeamWatch watch(devices(), interlock, params);
  KeepOutZone followed{{100, 150, 140, 270}, camera(), 40.0, "person", 25.0};
  watch.start(noisy_wall(1), camera(), {followed});
  const geom::PanTilt in_view = aim_at({450, 240});
  watch.set_beam(in_view);
  ASSERT_TRUE(ldv->set_laser(true).ok());
  EXPECT_TRUE(interlock.beam_in_view(in_view, camera(), 12.5, 40.0));
  EXPECT_FALSE(watch.hold_if_unwatched());
  watch.look(noisy_wall(2));
  EXPECT_FALSE(watch.beam_blocked());
  EXPECT_TRUE(*ldv->laser_on());

  const geom::PanTilt outside{in_view.pan_rad + 0.1, in_view.tilt_rad};
  EXPECT_FALSE(interlock.beam_in_view(outside, camera(), 12.5, 40.0));
  watch.set_beam(outside);
  WatchedPlant watched(plant, watch);
  const auto spot = watched.find_spot({}, {});
  EXPECT_FALSE(spot.ok());
  EXPECT_TRUE(watch.beam_blocked());
  EXPECT_FALSE(*ldv->laser_on());
  // Back in view: the next look finds the beam clear and the laser comes back on.
  watch.set_beam(in_view);
  watch.look(noisy_wall(3));
  EXPECT_FALSE(watch.beam_blocked());
  EXPECT_TRUE(*ldv->laser_on());
}

}  // namespace
}  // namespace ldv::control
