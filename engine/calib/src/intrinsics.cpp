#include "ldv/calib/intrinsics.h"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace ldv::calib {
namespace {

constexpr double kNoDistortionAboveFocalPx = 8000.0;

cv::Mat camera_matrix(const geom::Intrinsics& k) {
  return (cv::Mat_<double>(3, 3) << k.fx_px, 0, k.cx_px, 0, k.fy_px, k.cy_px, 0, 0, 1);
}

cv::Mat dist_coeffs(const geom::Intrinsics& k) {
  return (cv::Mat_<double>(1, 5) << k.k1, k.k2, 0, 0, 0);
}

}  // namespace

std::vector<cv::Point3f> BoardSpec::object_points() const {
  std::vector<cv::Point3f> pts;
  pts.reserve(static_cast<size_t>(inner_cols * inner_rows));
  for (int r = 0; r < inner_rows; ++r)
    for (int c = 0; c < inner_cols; ++c)
      pts.emplace_back(static_cast<float>(c * square_m), static_cast<float>(r * square_m), 0.0f);
  return pts;
}

BoardDetection detect_board(const cv::Mat& image, const BoardSpec& board) {
  BoardDetection det;
  if (image.empty()) return det;
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = image;
  }
  const cv::Size pattern(board.inner_cols, board.inner_rows);
  det.found = cv::findChessboardCorners(
      grey, pattern, det.corners_px,
      cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
  if (!det.found) return det;
  cv::cornerSubPix(grey, det.corners_px, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
  return det;
}

ZoomCalibration calibrate_zoom(int zoom_position,
                               const std::vector<std::vector<cv::Point2f>>& views,
                               const BoardSpec& board, cv::Size image_size,
                               const geom::Intrinsics* principal_point_from) {
  ZoomCalibration out;
  out.entry.zoom_position = zoom_position;
  out.views = static_cast<int>(views.size());
  if (views.size() < 3) {
    out.error = "intrinsics at zoom " + std::to_string(zoom_position) +
                ": need at least 3 board views, got " + std::to_string(views.size());
    return out;
  }
  const std::vector<cv::Point3f> obj = board.object_points();
  std::vector<std::vector<cv::Point3f>> objs(views.size(), obj);
  for (const auto& v : views) {
    if (v.size() != obj.size()) {
      out.error = "intrinsics: a view has " + std::to_string(v.size()) + " corners, expected " +
                  std::to_string(obj.size());
      return out;
    }
  }
  cv::Mat k, d;
  std::vector<cv::Mat> rvecs, tvecs;
  // One radial term: a PTZ zoom lens's k2 is small and, from a few board views, mostly fits the
  // corner noise (session 1's free k2 came out 40-1000x too large and dragged the principal point).
  int flags = cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3;
  cv::Mat std_intrinsics, std_extrinsics, per_view;
  double rms = cv::calibrateCamera(objs, views, image_size, k, d, rvecs, tvecs, std_intrinsics,
                                   std_extrinsics, per_view, flags);
  // stdDeviationsIntrinsics: fx, fy, cx, cy, k1, ...
  if (std_intrinsics.rows >= 4) {
    out.cx_sigma_px = std_intrinsics.at<double>(2);
    out.cy_sigma_px = std_intrinsics.at<double>(3);
  }
  if (principal_point_from) {
    out.cx_sigma_px = out.cy_sigma_px = 0.0;
    const double f = k.at<double>(0, 0);
    k = camera_matrix(*principal_point_from);
    k.at<double>(0, 0) = f;
    k.at<double>(1, 1) = f;
    d = cv::Mat::zeros(1, 5, CV_64F);
    flags |= cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_FIX_PRINCIPAL_POINT;
    rms = cv::calibrateCamera(objs, views, image_size, k, d, rvecs, tvecs, flags);
  }
  // At long focal lengths the views are nearly orthographic and radial distortion (which fades
  // roughly as 1/f on a zoom lens) is both tiny and poorly separable from the focal length and
  // the principal point: hold it at zero there.
  if (k.at<double>(0, 0) > kNoDistortionAboveFocalPx) {
    d = cv::Mat::zeros(1, 5, CV_64F);
    rms = cv::calibrateCamera(objs, views, image_size, k, d, rvecs, tvecs,
                              flags | cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_FIX_K1);
  }
  out.entry.intrinsics.fx_px = k.at<double>(0, 0);
  out.entry.intrinsics.fy_px = k.at<double>(1, 1);
  out.entry.intrinsics.cx_px = k.at<double>(0, 2);
  out.entry.intrinsics.cy_px = k.at<double>(1, 2);
  out.entry.intrinsics.k1 = d.at<double>(0);
  out.entry.intrinsics.k2 = d.at<double>(1);
  out.entry.intrinsics.width_px = image_size.width;
  out.entry.intrinsics.height_px = image_size.height;
  out.entry.reprojection_rms_px = rms;
  for (size_t i = 0; i < views.size(); ++i) {
    std::vector<cv::Point2f> proj;
    cv::projectPoints(obj, rvecs[i], tvecs[i], k, d, proj);
    double s2 = 0.0;
    for (size_t j = 0; j < proj.size(); ++j) {
      const cv::Point2f e = proj[j] - views[i][j];
      s2 += e.dot(e);
    }
    out.per_view_rms_px.push_back(std::sqrt(s2 / static_cast<double>(proj.size())));
  }
  if (!(out.entry.intrinsics.fx_px > 0.0) || !std::isfinite(rms)) {
    out.error = "intrinsics at zoom " + std::to_string(zoom_position) + ": calibrateCamera failed";
  }
  return out;
}

std::optional<Eigen::Vector2d> shared_principal_point(
    const std::vector<ZoomCalibration>& free_fits) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), weight = Eigen::Vector2d::Zero();
  for (const ZoomCalibration& z : free_fits) {
    if (!z.ok() || !(z.cx_sigma_px > 0.0) || !(z.cy_sigma_px > 0.0)) continue;
    const Eigen::Vector2d w(1.0 / (z.cx_sigma_px * z.cx_sigma_px),
                            1.0 / (z.cy_sigma_px * z.cy_sigma_px));
    sum += w.cwiseProduct(Eigen::Vector2d(z.entry.intrinsics.cx_px, z.entry.intrinsics.cy_px));
    weight += w;
  }
  if (!(weight.minCoeff() > 0.0)) return std::nullopt;
  return Eigen::Vector2d(sum.x() / weight.x(), sum.y() / weight.y());
}

std::optional<BoardPose> estimate_board_pose(const std::vector<cv::Point2f>& corners_px,
                                             const BoardSpec& board, const geom::Intrinsics& k) {
  const std::vector<cv::Point3f> obj = board.object_points();
  if (corners_px.size() != obj.size()) return std::nullopt;
  cv::Mat rvec, tvec;
  const cv::Mat km = camera_matrix(k), dm = dist_coeffs(k);
  if (!cv::solvePnP(obj, corners_px, km, dm, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE)) {
    return std::nullopt;
  }
  cv::Mat rm;
  cv::Rodrigues(rvec, rm);
  BoardPose pose;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pose.camera_from_board.rotation(r, c) = rm.at<double>(r, c);
    pose.camera_from_board.translation(r) = tvec.at<double>(r);
  }
  Eigen::Vector3d n = pose.camera_from_board.rotation.col(2);
  double offset = n.dot(pose.camera_from_board.translation);
  if (offset < 0.0) {
    n = -n;
    offset = -offset;
  }
  pose.plane.normal_in_camera = n;
  pose.plane.offset_m = offset;
  std::vector<cv::Point2f> proj;
  cv::projectPoints(obj, rvec, tvec, km, dm, proj);
  double s2 = 0.0;
  for (size_t j = 0; j < proj.size(); ++j) {
    const cv::Point2f e = proj[j] - corners_px[j];
    s2 += e.dot(e);
  }
  pose.reprojection_rms_px = std::sqrt(s2 / static_cast<double>(proj.size()));
  return pose;
}

}  // namespace ldv::calib
