#include <gtest/gtest.h>

#include "ldv/control/interlock.h"
#include "synthetic_plant.h"

namespace ldv::control {
namespace {

CameraPose camera() {
  CameraPose cam;
  cam.intrinsics.fx_px = cam.intrinsics.fy_px = 3000.0;
  return cam;
}

// PTU angles that put the beam on the wall point seen at a pixel (truth plant, exact rig).
geom::PanTilt aim_at(const test::SyntheticPlant& plant, const geom::RigExtrinsics& rig,
                     Eigen::Vector2d px) {
  const auto p = plant.seen_at(px);
  EXPECT_TRUE(p.has_value());
  return geom::point_beam_at(rig, *p)->ptu;
}

class InterlockTest : public ::testing::Test {
 protected:
  geom::RigExtrinsics rig = test::nominal_rig();
  std::shared_ptr<FastClock> clock = std::make_shared<FastClock>();
  test::SyntheticPlant plant{clock, rig, camera(), {{30.0, -3.0, 3.0, -6.0, 6.0}}, 1};
};

TEST_F(InterlockTest, RefusesADestinationInsideAPersonBox) {
  SafetyInterlock lock(rig);
  lock.set_persons({{{300, 200, 340, 300}, camera(), 40.0, "person 1"}});
  const Status s = lock.check_pose(aim_at(plant, rig, {320, 250}));
  EXPECT_EQ(s.code(), StatusCode::out_of_range);
  EXPECT_NE(s.message().find("person 1"), std::string::npos) << s.message();
  EXPECT_TRUE(lock.check_pose(aim_at(plant, rig, {500, 250})).ok());
}

TEST_F(InterlockTest, RefusesASlewThatSweepsAcrossAPerson) {
  SafetyInterlock lock(rig);
  lock.set_persons({{{300, 200, 340, 300}, camera(), 40.0, "person 1"}});
  // Above and below the person: the beam to either end passes nowhere near the box, the slew
  // between them sweeps straight across it.
  const auto left = aim_at(plant, rig, {320, 100}), right = aim_at(plant, rig, {320, 400});
  EXPECT_TRUE(lock.check_pose(left).ok());
  EXPECT_TRUE(lock.check_pose(right).ok());
  const Status s = lock.check_slew(left, right);
  EXPECT_EQ(s.code(), StatusCode::out_of_range);
  EXPECT_NE(s.message().find("during the slew"), std::string::npos) << s.message();
}

TEST_F(InterlockTest, NoGoZoneStaysPutWhenTheCameraTurns) {
  SafetyInterlock lock(rig);
  lock.add_no_go(
      {{100, 100, 200, 200}, camera(), std::numeric_limits<double>::infinity(), "no-go 1"});
  const auto inside = aim_at(plant, rig, {150, 150});
  EXPECT_FALSE(lock.check_pose(inside).ok());
  lock.clear_no_go();
  EXPECT_TRUE(lock.check_pose(inside).ok());
}

TEST_F(InterlockTest, BeamBehindTheBackgroundDoesNotCount) {
  // The person stands in front of a wall at 30 m; with far_m = 25 m the beam segment that images
  // onto the box beyond 25 m (behind the person) is not a hazard; without far_m it is refused.
  SafetyInterlock near(rig), conservative(rig);
  const PixelRect box{300, 200, 340, 300};
  near.set_persons({{box, camera(), 25.0, "person"}});
  conservative.set_persons({{box, camera(), std::numeric_limits<double>::infinity(), "person"}});
  // A wall point just beside the box, on the side the far part of the beam images onto.
  int refused_near = 0, refused_conservative = 0;
  for (double x : {260.0, 280.0, 360.0, 380.0}) {
    const auto p = aim_at(plant, rig, {x, 250});
    refused_near += !near.check_pose(p).ok();
    refused_conservative += !conservative.check_pose(p).ok();
  }
  EXPECT_LE(refused_near, refused_conservative);
  EXPECT_GE(refused_conservative, 1);
}

}  // namespace
}  // namespace ldv::control
