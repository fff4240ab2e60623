// The spot search along the projected laser ray, end to end with the geometry: a rig, a laser
// ray, the epipolar segment between 2 and 200 m, a synthetic spot where the ray meets a wall, a
// decoy spot off the ray, and triangulation of what the detector found.
#include <gtest/gtest.h>

#include "ldv/geometry/pointing.h"
#include "ldv/geometry/triangulation.h"
#include "ldv/vision/spot.h"
#include "synthetic.h"

namespace ldv::vision {
namespace {

geom::RigExtrinsics rig_for_test() {
  // As tests/geometry's nominal rig: a 45-degree off-centre mirror 0.15 m in front of the lens
  // sends the beam along +X of L; the camera, 1 m further along Z, looks the same way.
  geom::RigExtrinsics rig;
  rig.ptu_t_in_ldv_m = Eigen::Vector3d(0.0, 0.0, 0.15);
  rig.ptu_r0 = geom::rot_pan(geom::deg_to_rad(-45.0));
  rig.mirror_normal_in_ptu = Eigen::Vector3d(0, 0, -1);
  rig.mirror_offset_in_ptu_m = 0.02;
  rig.camera_r0 = geom::rot_pan(geom::deg_to_rad(90.0));
  rig.camera_t_in_ldv_m = Eigen::Vector3d(0.0, 0.0, 1.15);
  return rig;
}

TEST(EpipolarSpot, FindsTheSpotOnTheRayAndTriangulatesIt) {
  const geom::RigExtrinsics rig = rig_for_test();
  geom::Intrinsics k;
  k.fx_px = k.fy_px = 1500.0;
  k.cx_px = 319.5;
  k.cy_px = 239.5;
  const cv::Size size(640, 480);
  cv::RNG rng(61);
  int checked = 0;
  for (double distance : {6.0, 15.0, 40.0, 120.0}) {
    const double pan = 0.02 * (checked - 1.5), tilt = 0.01 * checked;
    const auto ray = geom::laser_ray(rig, pan, tilt);
    ASSERT_TRUE(ray);
    const Eigen::Vector3d hit = ray->virtual_source_in_ldv + distance * ray->direction_in_ldv;
    // Project the hit into the camera (camera at pan = tilt = 0).
    const geom::Rigid3 ldv_from_cam = geom::ldv_from_camera(rig, 0.0, 0.0);
    const auto px = geom::project(k, ldv_from_cam.inverse() * hit);
    ASSERT_TRUE(px);
    ASSERT_TRUE(geom::in_image(k, *px, 20.0)) << "distance " << distance;
    const cv::Mat bg = testing::textured_background(size, rng);
    cv::Mat on_f = bg.clone();
    testing::add_spot(on_f, px->x(), px->y(), {1.5, 90.0, 0.0, 0.2}, rng);
    // A brighter decoy elsewhere in the image, off the ray.
    testing::add_spot(on_f, std::fmod(px->x() + 200.0, 600.0) + 20.0,
                      std::fmod(px->y() + 150.0, 440.0) + 20.0, {1.5, 200.0, 0.0, 0.2}, rng);
    const cv::Mat on = testing::expose(on_f, rng), off = testing::expose(bg, rng);
    SpotSearchRegion region;
    region.epipolar = geom::epipolar_segment(rig, k, 0.0, 0.0, pan, tilt, 2.0, 200.0).pixels;
    ASSERT_GE(region.epipolar.size(), 2u);
    const auto d = detect_spot_difference(on, off, region);
    ASSERT_TRUE(d) << "distance " << distance;
    EXPECT_LT((d->pixel - *px).norm(), 0.1) << "distance " << distance;
    const auto tri = geom::triangulate_spot(rig, k, 0.0, 0.0, pan, tilt, d->pixel);
    ASSERT_TRUE(tri);
    // Depth error grows like D^2 dx / (f B) (eq. 9): allow three times that for dx = 0.1 px.
    const double allowed = 3.0 * distance * distance * (0.1 / k.fx_px) / 1.0 + 1e-3;
    EXPECT_NEAR(tri->distance_m, distance, allowed) << "distance " << distance;
    ++checked;
  }
  EXPECT_EQ(checked, 4);
}

}  // namespace
}  // namespace ldv::vision
