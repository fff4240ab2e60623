#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "ldv/control/empty_view.h"
#include "ldv/geometry/triangulation.h"
#include "synthetic_plant.h"

namespace ldv::control {
namespace {

CameraPose pose(double pan_deg, double tilt_deg, double f_px) {
  CameraPose cam;
  cam.pan_rad = geom::deg_to_rad(pan_deg);
  cam.tilt_rad = geom::deg_to_rad(tilt_deg);
  cam.intrinsics.fx_px = cam.intrinsics.fy_px = f_px;
  return cam;
}

// The scene as a function of direction (the camera turns about its optical centre): smooth
// shading, a sharp vertical edge between two walls, and sensor noise. `person` is drawn over it
// in this view's pixels.
cv::Mat view_of(const geom::RigExtrinsics& rig, const CameraPose& cam, unsigned noise_seed,
                const cv::Rect& person = {}) {
  const geom::Intrinsics& k = cam.intrinsics;
  cv::Mat img(k.height_px, k.width_px, CV_8UC3);
  for (int v = 0; v < img.rows; ++v) {
    for (int u = 0; u < img.cols; ++u) {
      const Eigen::Vector3d d =
          geom::camera_ray_in_ldv(rig, k, cam.pan_rad, cam.tilt_rad, Eigen::Vector2d(u, v))
              .direction;
      const double az = std::atan2(d.x(), d.z()), el = std::asin(d.y());
      const double shade = 100 + 40 * std::sin(6 * az) * std::cos(4 * el);
      const double wall = az > 0.05 ? 50 : 0;
      img.at<cv::Vec3b>(v, u) = cv::Vec3b(cv::saturate_cast<std::uint8_t>(shade + wall),
                                          cv::saturate_cast<std::uint8_t>(shade + 20),
                                          cv::saturate_cast<std::uint8_t>(shade - wall / 2));
    }
  }
  if (!person.empty()) cv::rectangle(img, person, cv::Scalar(40, 40, 200), cv::FILLED);
  cv::Mat noise(img.size(), CV_8UC3);
  cv::setRNGSeed(int(noise_seed));
  cv::randn(noise, 0, 3);
  cv::add(img, noise, img);
  return img;
}

class EmptyViewTest : public ::testing::Test {
 protected:
  geom::RigExtrinsics rig = test::nominal_rig();
  EmptyView wide{cv::Mat(), pose(0, 0, 1000)};
  CameraPose zoomed = pose(5, -2, 3000);  // turned towards the person and zoomed 3x
  void SetUp() override { wide.bgr = view_of(rig, wide.camera, 1); }
};

TEST_F(EmptyViewTest, SomebodyStandingInTheNewViewIsARegionThere) {
  const cv::Rect person(300, 100, 90, 300);
  const auto regions =
      regions_unlike_empty_view(rig, wide, view_of(rig, zoomed, 2, person), zoomed);
  ASSERT_EQ(regions.size(), 1u);
  const cv::Rect r = regions.front();
  // Found at the wide view's resolution (3 frame pixels each), grown by its clean-up: it holds
  // the person, with a few of its pixels around them.
  EXPECT_EQ((r & person), person);
  EXPECT_LE(r.width, person.width + 24);
  EXPECT_LE(r.height, person.height + 24);
}

TEST_F(EmptyViewTest, TheSameSceneEmptyGivesNothing) {
  // The sharp edge between the walls crosses the view: misregistered by a pixel it would show.
  EXPECT_TRUE(regions_unlike_empty_view(rig, wide, view_of(rig, zoomed, 2), zoomed).empty());
  EXPECT_TRUE(
      regions_unlike_empty_view(rig, wide, view_of(rig, wide.camera, 3), wide.camera).empty());
}

TEST_F(EmptyViewTest, WhatTheEmptyViewNeverSawIsNotJudged) {
  // Turned 40 degrees away: no overlap with the wide view's 35 degree half-width on that side.
  const CameraPose away = pose(75, 0, 3000);
  EXPECT_TRUE(regions_unlike_empty_view(rig, wide, view_of(rig, away, 2, {300, 100, 90, 300}), away)
                  .empty());
  EXPECT_TRUE(regions_unlike_empty_view(rig, EmptyView{}, view_of(rig, zoomed, 2), zoomed).empty());
  EXPECT_TRUE(regions_unlike_empty_view(rig, wide, cv::Mat(), zoomed).empty());
}

TEST_F(EmptyViewTest, TheFrameComparedIsLeftAsItWas) {
  // The mission segments the same frame afterwards: the comparison's blur to the empty view's
  // pixel size must not reach it (a cv::Mat header copy shares the pixels).
  const cv::Mat frame = view_of(rig, zoomed, 2, {300, 100, 90, 300});
  const cv::Mat before = frame.clone();
  (void)regions_unlike_empty_view(rig, wide, frame, zoomed);
  EXPECT_EQ(cv::norm(frame, before, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace ldv::control
