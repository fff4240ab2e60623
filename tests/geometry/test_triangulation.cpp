#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ldv/geometry/depth_error.h"
#include "ldv/geometry/pointing.h"
#include "ldv/geometry/triangulation.h"
#include "test_support.h"

namespace ldv::geom {
namespace {

Intrinsics tele(double f_px) {
  Intrinsics k;
  k.fx_px = k.fy_px = f_px;
  return k;
}

TEST(Triangulation, ExactRaysRecoverThePoint) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ang(-0.2, 0.2), dist(2.0, 200.0);
  for (int i = 0; i < 300; ++i) {
    const RigExtrinsics rig = test::random_rig(rng);
    const auto ray = laser_ray(rig, ang(rng), ang(rng));
    ASSERT_TRUE(ray);
    const double d = dist(rng);
    const Eigen::Vector3d p = ray->virtual_source_in_ldv + d * ray->direction_in_ldv;
    const Ray3 cam{rig.camera_t_in_ldv_m, (p - rig.camera_t_in_ldv_m).normalized()};
    const auto t = triangulate(cam, {ray->virtual_source_in_ldv, ray->direction_in_ldv});
    ASSERT_TRUE(t);
    EXPECT_LT((t->point_in_ldv - p).norm(), 1e-9) << "at " << d << " m";
    EXPECT_NEAR(t->distance_m, d, 1e-9);
    EXPECT_LT(t->ray_gap_m, 1e-9);
  }
}

TEST(Triangulation, ThroughPixelsMatchesTheSpot) {
  const RigExtrinsics rig = test::nominal_rig();
  const Intrinsics k = tele(6456.0);
  const double cam_pan = 0.0, cam_tilt = 0.0;
  const auto ray = laser_ray(rig, 0.01, -0.005);
  ASSERT_TRUE(ray);
  const Eigen::Vector3d p = ray->virtual_source_in_ldv + 6.2 * ray->direction_in_ldv;
  const auto px = project(k, ldv_from_camera(rig, cam_pan, cam_tilt).inverse() * p);
  ASSERT_TRUE(px);
  const auto t = triangulate_spot(rig, k, cam_pan, cam_tilt, 0.01, -0.005, *px);
  ASSERT_TRUE(t);
  EXPECT_NEAR(t->distance_m, 6.2, 1e-9);
}

TEST(Triangulation, RayGapReportsMismatchedRays) {
  const Ray3 a{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0)};
  const Ray3 b{Eigen::Vector3d(5, 1, -3), Eigen::Vector3d(0, 0, 1)};
  const auto t = triangulate(a, b);
  ASSERT_TRUE(t);
  EXPECT_NEAR(t->ray_gap_m, 1.0, 1e-12);
  EXPECT_NEAR((t->point_in_ldv - Eigen::Vector3d(5, 0.5, 0)).norm(), 0.0, 1e-12);
}

TEST(Triangulation, ParallelRaysHaveNoSolution) {
  const Ray3 a{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0)};
  const Ray3 b{Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 0, 0)};
  EXPECT_FALSE(triangulate(a, b));
}

// With noisy spot pixels the spread of D follows eq. 9 (dD = D^2 dx / (f B)).
TEST(Triangulation, MonteCarloSpreadMatchesEq9) {
  const RigExtrinsics rig = test::nominal_rig();
  const double f_px = 6456.0;
  const Intrinsics k = tele(f_px);
  const auto ray = laser_ray(rig, 0.0, 0.0);
  ASSERT_TRUE(ray);
  const double baseline_m = (rig.camera_t_in_ldv_m - ray->virtual_source_in_ldv).norm();
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 1.0);  // 1 px
  for (double d : {5.0, 10.0, 30.0, 60.0, 100.0}) {
    const Eigen::Vector3d p = ray->virtual_source_in_ldv + d * ray->direction_in_ldv;
    const auto px = project(k, ldv_from_camera(rig, 0, 0).inverse() * p);
    ASSERT_TRUE(px);
    double sum = 0, sum2 = 0;
    const int n = 4000;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d noisy = *px + Eigen::Vector2d(noise(rng), noise(rng));
      const auto t = triangulate_spot(rig, k, 0, 0, 0, 0, noisy);
      ASSERT_TRUE(t);
      sum += t->distance_m;
      sum2 += t->distance_m * t->distance_m;
    }
    const double mean = sum / n;
    const double std_m = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
    DepthErrorModel model;
    model.pixel_error_px = 1.0;
    model.focal_px = f_px;
    model.ptu_resolution_rad = 0.0;
    model.baseline_m = baseline_m;
    const double predicted = model.absolute_error_m(d);
    EXPECT_NEAR(std_m / predicted, 1.0, 0.2)
        << "at " << d << " m: spread " << std_m << " m, eq. 9 " << predicted << " m";
  }
}

TEST(Epipolar, SegmentContainsTheSpotAndRunsNearToFar) {
  const RigExtrinsics rig = test::nominal_rig();
  const Intrinsics k = tele(938.0);
  const auto seg = epipolar_segment(rig, k, 0, 0, 0.02, 0.01, 2.0, 200.0, 128);
  ASSERT_GT(seg.pixels.size(), 100u);
  const auto ray = laser_ray(rig, 0.02, 0.01);
  const Eigen::Vector3d p = ray->virtual_source_in_ldv + 20.0 * ray->direction_in_ldv;
  const Eigen::Vector2d px = *project(k, ldv_from_camera(rig, 0, 0).inverse() * p);
  double best = 1e9;
  for (std::size_t i = 0; i + 1 < seg.pixels.size(); ++i) {
    const Eigen::Vector2d a = seg.pixels[i], b = seg.pixels[i + 1];
    const double t =
        std::clamp((px - a).dot(b - a) / std::max(1e-12, (b - a).squaredNorm()), 0.0, 1.0);
    best = std::min(best, (a + t * (b - a) - px).norm());
  }
  EXPECT_LT(best, 1e-6);
  EXPECT_LT(seg.distances_m.front(), seg.distances_m.back());
}

}  // namespace
}  // namespace ldv::geom
