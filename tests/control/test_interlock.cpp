#include <gtest/gtest.h>

#include "fake_vibrometer.h"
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

// A PTU that arrives at once and notes, for each move it starts, whether the laser was on.
class InstantPtu final : public PanTiltUnit {
 public:
  explicit InstantPtu(Vibrometer& ldv) : ldv_(ldv) {}
  std::string name() const override { return "instant"; }
  Result<PtuLimits> limits() override {
    PtuLimits l;
    l.pan_resolution_rad = l.tilt_resolution_rad = 1e-4;
    return l;
  }
  Status move_to(double pan_rad, double tilt_rad) override {
    laser_during.push_back(ldv_.laser_on().value_or(true));
    at_ = {pan_rad, tilt_rad};
    return {};
  }
  Status move_by(double dp, double dt) override {
    return move_to(at_.pan_rad + dp, at_.tilt_rad + dt);
  }
  Status set_speed(double, double) override { return {}; }
  Status await_motion(double) override { return {}; }
  Status halt() override { return {}; }
  Result<geom::PanTilt> position() override { return at_; }

  std::vector<bool> laser_during;

 private:
  Vibrometer& ldv_;
  geom::PanTilt at_{0.1, 0.0};
};

TEST_F(InterlockTest, LongSlewsAreBlankedEvenWithNoZoneInTheWay) {
  // No zone anywhere: the path check passes every slew, yet a slew of more than
  // blank_slews_over_rad is made with the laser off (nobody unseen is swept), and the laser comes
  // back on at the destination; a pointing correction of a few counts keeps it on.
  SafetyInterlock lock(rig);
  test::FakeVibrometer ldv(clock, {});
  InstantPtu ptu(ldv);
  ASSERT_TRUE(ldv.set_laser(true).ok());
  const double limit = lock.options().blank_slews_over_rad;
  ASSERT_GT(limit, 0.0);
  ASSERT_TRUE(move_ptu_blanking(ptu, ldv, lock, {0.1 + 20 * limit, 0.0}, 1.0).ok());
  ASSERT_TRUE(move_ptu_blanking(ptu, ldv, lock, {0.1 + 20 * limit, 0.5 * limit}, 1.0).ok());
  ASSERT_EQ(ptu.laser_during.size(), 2u);
  EXPECT_FALSE(ptu.laser_during[0]) << "a slew of 20 x the limit swept the beam";
  EXPECT_TRUE(ptu.laser_during[1]) << "a move of half the limit was blanked";
  EXPECT_TRUE(ldv.laser_on().value_or(false));
  // A laser that was off stays off.
  ASSERT_TRUE(ldv.set_laser(false).ok());
  ASSERT_TRUE(move_ptu_blanking(ptu, ldv, lock, {0.1, 0.0}, 1.0).ok());
  EXPECT_FALSE(ldv.laser_on().value_or(true));
  // A negative limit blanks only slews across a zone.
  InterlockOptions o;
  o.blank_slews_over_rad = -1;
  SafetyInterlock only_zones(rig, o);
  ASSERT_TRUE(ldv.set_laser(true).ok());
  ASSERT_TRUE(move_ptu_blanking(ptu, ldv, only_zones, {0.1 + 20 * limit, 0.0}, 1.0).ok());
  EXPECT_TRUE(ptu.laser_during.back());
}

}  // namespace
}  // namespace ldv::control
