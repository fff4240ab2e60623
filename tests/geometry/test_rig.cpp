#include <gtest/gtest.h>

#include <random>

#include "ldv/geometry/pointing.h"
#include "ldv/geometry/rig.h"
#include "test_support.h"

namespace ldv::geom {
namespace {

TEST(Rotation, PanTurnsForwardRightAndTiltUp) {
  const Eigen::Vector3d z(0, 0, 1);
  EXPECT_GT((rot_pan(0.1) * z).x(), 0.0);
  EXPECT_LT((rot_tilt(0.1) * z).y(), 0.0);
}

TEST(Rotation, AxisAngleRoundTrip) {
  const Eigen::Vector3d w(0.3, -0.2, 0.5);
  const Eigen::Matrix3d r = rotation_from_axis_angle<double>(w);
  EXPECT_NEAR((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((axis_angle_from_rotation(r) - w).norm(), 0.0, 1e-12);
}

TEST(Rig, NominalBeamLeavesAlongPlusX) {
  const auto ray = laser_ray(test::nominal_rig(), 0.0, 0.0);
  ASSERT_TRUE(ray);
  EXPECT_NEAR((ray->direction_in_ldv - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(Rig, ReflectionInvariantsOverRandomRigs) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ang(-0.3, 0.3), dist(2.0, 200.0);
  int checked = 0;
  for (int i = 0; i < 500; ++i) {
    const RigExtrinsics rig = test::random_rig(rng);
    const auto ray = laser_ray(rig, ang(rng), ang(rng));
    if (!ray) continue;
    ++checked;
    const Eigen::Vector3d& n = ray->mirror_normal_in_ldv;
    const double d = n.dot(ray->mirror_hit_in_ldv);
    EXPECT_NEAR(ray->direction_in_ldv.norm(), 1.0, 1e-12);
    // The virtual source is the mirror image of the fore lens; imaging twice is the identity.
    EXPECT_NEAR((reflect_point(Eigen::Vector3d::Zero(), n, d) - ray->virtual_source_in_ldv).norm(),
                0, 1e-12);
    const Eigen::Vector3d q(0.3, -0.7, 2.0);
    EXPECT_NEAR((reflect_point(reflect_point(q, n, d), n, d) - q).norm(), 0.0, 1e-12);
    // The optical path through the mirror equals the straight distance from the virtual source.
    const Eigen::Vector3d p = ray->virtual_source_in_ldv + dist(rng) * ray->direction_in_ldv;
    EXPECT_NEAR(optical_path_m(*ray, p), (p - ray->virtual_source_in_ldv).norm(), 1e-9);
    // The beam actually passes through the mirror hit point.
    const Eigen::Vector3d to_hit = ray->mirror_hit_in_ldv - ray->virtual_source_in_ldv;
    EXPECT_NEAR(to_hit.normalized().dot(ray->direction_in_ldv), 1.0, 1e-12);
  }
  EXPECT_GT(checked, 450);
}

TEST(Pointing, InversePointingHitsTargetsOverPtuRange) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ang(-0.25, 0.25), dist(3.0, 150.0);
  double worst = 0.0;
  for (int i = 0; i < 400; ++i) {
    const RigExtrinsics rig = test::random_rig(rng);
    const double pan = ang(rng), tilt = ang(rng);
    const auto ray = laser_ray(rig, pan, tilt);
    ASSERT_TRUE(ray);
    const Eigen::Vector3d target = ray->virtual_source_in_ldv + dist(rng) * ray->direction_in_ldv;
    const auto sol = point_beam_at(rig, target);
    ASSERT_TRUE(sol) << "rig " << i;
    const auto got = laser_ray(rig, sol->ptu.pan_rad, sol->ptu.tilt_rad);
    ASSERT_TRUE(got);
    const Eigen::Vector3d v = target - got->virtual_source_in_ldv;
    const double err =
        std::atan2(v.cross(got->direction_in_ldv).norm(), v.dot(got->direction_in_ldv));
    worst = std::max(worst, err);
    EXPECT_NEAR(sol->ptu.pan_rad, pan, 1e-6) << "rig " << i;
    EXPECT_NEAR(sol->ptu.tilt_rad, tilt, 1e-6) << "rig " << i;
  }
  EXPECT_LT(worst, 1e-6) << "worst angular error " << worst << " rad";
}

TEST(Pointing, SolvePanTiltForVectorIsExact) {
  const Eigen::Matrix3d r0 = rotation_from_axis_angle<double>(Eigen::Vector3d(0.1, 0.2, -0.1));
  const Eigen::Vector3d v_head = Eigen::Vector3d(0.1, 0.2, -1).normalized();
  const Eigen::Vector3d target = pan_tilt_rotation<double>(r0, 0.4, -0.25) * v_head;
  const auto sol = solve_pan_tilt_for_vector(r0, v_head, target, {0.3, -0.2});
  ASSERT_TRUE(sol);
  EXPECT_NEAR(sol->pan_rad, 0.4, 1e-12);
  EXPECT_NEAR(sol->tilt_rad, -0.25, 1e-12);
}

}  // namespace
}  // namespace ldv::geom
