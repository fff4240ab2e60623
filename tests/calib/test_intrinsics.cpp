// Intrinsics per zoom from rendered checkerboards (a homography warp of a board texture: a pinhole
// camera without distortion), and the board pose the extrinsic step uses.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "ldv/calib/intrinsics.h"
#include "ldv/calib/validation.h"

namespace ldv::calib {
namespace {

// Board texture: `px_per_square` pixels per square, one white square of margin around the pattern.
cv::Mat board_texture(const BoardSpec& b, int px_per_square) {
  const int cols = b.inner_cols + 1, rows = b.inner_rows + 1;
  cv::Mat t((rows + 2) * px_per_square, (cols + 2) * px_per_square, CV_8UC1, cv::Scalar(255));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if ((r + c) % 2 == 0)
        cv::rectangle(t,
                      cv::Rect((c + 1) * px_per_square, (r + 1) * px_per_square, px_per_square,
                               px_per_square),
                      cv::Scalar(0), cv::FILLED);
  return t;
}

// Renders the board with pose (rvec, tvec) of its frame in the camera; corner (0,0) of the
// object points is the first inner corner.
cv::Mat render(const BoardSpec& b, const geom::Intrinsics& k, const cv::Vec3d& rvec,
               const cv::Vec3d& tvec) {
  const int pps = 40;
  const cv::Mat tex = board_texture(b, pps);
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  const cv::Matx33d km(k.fx_px, 0, k.cx_px, 0, k.fy_px, k.cy_px, 0, 0, 1);
  // Texture pixel (u, v) -> board metres: first inner corner at texture (2 pps, 2 pps).
  const double s = b.square_m / pps;
  const cv::Matx33d tex_to_board(s, 0, -2 * pps * s, 0, s, -2 * pps * s, 0, 0, 1);
  const cv::Matx33d board_to_img = km * cv::Matx33d(r(0, 0), r(0, 1), tvec[0], r(1, 0), r(1, 1),
                                                    tvec[1], r(2, 0), r(2, 1), tvec[2]);
  // Texture pixel centres are at integer coordinates; shift by half a pixel both ways.
  const cv::Matx33d h = board_to_img * tex_to_board;
  cv::Mat img;
  cv::warpPerspective(tex, img, cv::Mat(h), cv::Size(k.width_px, k.height_px), cv::INTER_AREA,
                      cv::BORDER_CONSTANT, cv::Scalar(128));
  cv::Mat bgr;
  cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

TEST(Intrinsics, CalibratesAZoomFromRenderedBoards) {
  BoardSpec b;
  b.square_m = 0.05;
  geom::Intrinsics k;
  k.fx_px = 900.0;
  k.fy_px = 900.0;
  k.cx_px = 322.0;
  k.cy_px = 236.0;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> ang(-0.45, 0.45), off(-0.08, 0.08);
  std::vector<std::vector<cv::Point2f>> views;
  int tries = 0;
  while (views.size() < 10 && tries++ < 40) {
    const cv::Vec3d rvec(ang(rng), ang(rng), 0.1 * ang(rng));
    const cv::Vec3d tvec(-0.2 + off(rng), -0.12 + off(rng), 0.9 + 2.0 * off(rng));
    const cv::Mat img = render(b, k, rvec, tvec);
    const BoardDetection det = detect_board(img, b);
    if (det.found) views.push_back(det.corners_px);
  }
  ASSERT_GE(views.size(), 6u) << "rendered boards detected: " << views.size();
  const ZoomCalibration zc = calibrate_zoom(1234, views, b, cv::Size(k.width_px, k.height_px));
  ASSERT_TRUE(zc.ok()) << zc.error;
  EXPECT_EQ(zc.entry.zoom_position, 1234);
  EXPECT_NEAR(zc.entry.intrinsics.fx_px, k.fx_px, 0.01 * k.fx_px) << zc.entry.intrinsics.fx_px;
  EXPECT_NEAR(zc.entry.intrinsics.fy_px, k.fy_px, 0.01 * k.fy_px) << zc.entry.intrinsics.fy_px;
  EXPECT_NEAR(zc.entry.intrinsics.cx_px, k.cx_px, 5.0) << zc.entry.intrinsics.cx_px;
  EXPECT_NEAR(zc.entry.intrinsics.cy_px, k.cy_px, 5.0) << zc.entry.intrinsics.cy_px;
  EXPECT_LT(zc.entry.reprojection_rms_px, 0.3) << zc.entry.reprojection_rms_px;
  EXPECT_EQ(zc.per_view_rms_px.size(), views.size());
}

TEST(Intrinsics, BoardPoseGivesThePlane) {
  BoardSpec b;
  b.square_m = 0.05;
  geom::Intrinsics k;
  k.fx_px = k.fy_px = 1200.0;
  const cv::Vec3d rvec(0.2, -0.3, 0.05), tvec(-0.2, -0.1, 1.5);
  const BoardDetection det = detect_board(render(b, k, rvec, tvec), b);
  ASSERT_TRUE(det.found);
  const auto pose = estimate_board_pose(det.corners_px, b, k);
  ASSERT_TRUE(pose);
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  const Eigen::Vector3d n(r(0, 2), r(1, 2), r(2, 2));
  const double offset = n.dot(Eigen::Vector3d(tvec[0], tvec[1], tvec[2]));
  const double sign = offset < 0 ? -1.0 : 1.0;
  EXPECT_LT((pose->plane.normal_in_camera - sign * n).norm(), 5e-3);
  EXPECT_NEAR(pose->plane.offset_m, std::abs(offset), 5e-3);
  EXPECT_LT(pose->reprojection_rms_px, 0.3);
}

TEST(Intrinsics, ReportsThePrincipalPointsSpreadAndHoldsItWhenGiven) {
  BoardSpec b;
  b.square_m = 0.05;
  geom::Intrinsics k;
  k.fx_px = k.fy_px = 900.0;
  k.cx_px = 322.0;
  k.cy_px = 236.0;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> ang(-0.45, 0.45), off(-0.08, 0.08);
  std::vector<std::vector<cv::Point2f>> views;
  for (int tries = 0; views.size() < 8 && tries < 40; ++tries) {
    const cv::Vec3d rvec(ang(rng), ang(rng), 0.1 * ang(rng));
    const cv::Vec3d tvec(-0.2 + off(rng), -0.12 + off(rng), 0.9 + 2.0 * off(rng));
    const BoardDetection det = detect_board(render(b, k, rvec, tvec), b);
    if (det.found) views.push_back(det.corners_px);
  }
  ASSERT_GE(views.size(), 6u);
  const cv::Size size(k.width_px, k.height_px);
  const ZoomCalibration free_fit = calibrate_zoom(0, views, b, size);
  ASSERT_TRUE(free_fit.ok()) << free_fit.error;
  EXPECT_GT(free_fit.cx_sigma_px, 0.0);
  EXPECT_GT(free_fit.cy_sigma_px, 0.0);
  EXPECT_LT(free_fit.cx_sigma_px, 5.0);
  geom::Intrinsics held = free_fit.entry.intrinsics;
  held.cx_px += 1.5;
  const ZoomCalibration fixed = calibrate_zoom(0, views, b, size, &held);
  ASSERT_TRUE(fixed.ok()) << fixed.error;
  EXPECT_DOUBLE_EQ(fixed.entry.intrinsics.cx_px, held.cx_px);
  EXPECT_DOUBLE_EQ(fixed.cx_sigma_px, 0.0);
}

TEST(Intrinsics, SharedPrincipalPointIsTheInverseVarianceMean) {
  ZoomCalibration a, c, failed, held;
  a.entry.intrinsics.cx_px = 320.0;
  a.entry.intrinsics.cy_px = 240.0;
  a.cx_sigma_px = a.cy_sigma_px = 1.0;
  c.entry.intrinsics.cx_px = 330.0;
  c.entry.intrinsics.cy_px = 230.0;
  c.cx_sigma_px = 3.0;  // weight 1/9 of a's
  c.cy_sigma_px = 1.0;  // the same weight as a's
  failed.error = "no views";
  failed.cx_sigma_px = failed.cy_sigma_px = 0.1;
  held.entry.intrinsics.cx_px = 999;  // held principal point: no sigma, no say
  const auto pp = shared_principal_point({a, c, failed, held});
  ASSERT_TRUE(pp.has_value());
  EXPECT_NEAR(pp->x(), (320.0 + 330.0 / 9.0) / (1.0 + 1.0 / 9.0), 1e-9);
  EXPECT_NEAR(pp->y(), 235.0, 1e-9);
  EXPECT_FALSE(shared_principal_point({failed, held}).has_value());
}

TEST(Intrinsics, TooFewViewsIsAnError) {
  const ZoomCalibration zc = calibrate_zoom(0, {}, BoardSpec{}, cv::Size(640, 480));
  EXPECT_FALSE(zc.ok());
  EXPECT_NE(zc.error.find("at least 3"), std::string::npos) << zc.error;
}

TEST(Validation, PlaneFitMeasuresTheScatter) {
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Eigen::Vector3d> pts;
  const Eigen::Vector3d n = Eigen::Vector3d(1, 0.2, -0.1).normalized();
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  for (int i = 0; i < 400; ++i)
    pts.push_back(6.2 * n + (i % 20 - 10) * 0.05 * u + (i / 20 - 10) * 0.05 * v + noise(rng) * n);
  const PlaneFit f = fit_plane(pts);
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(std::abs(f.normal.dot(n)), 1.0, 1e-3);
  EXPECT_NEAR(f.rms_error_m, 0.01, 0.001);
  EXPECT_NEAR(f.mean_abs_error_m, 0.01 * std::sqrt(2.0 / 3.14159265), 0.001);
}

}  // namespace
}  // namespace ldv::calib
