#include "ldv/control/empty_view.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "channel_change.h"
#include "ldv/geometry/triangulation.h"

namespace ldv::control {

std::vector<cv::Rect> regions_unlike_empty_view(const geom::RigExtrinsics& rig,
                                                const EmptyView& empty, const cv::Mat& frame_bgr,
                                                const CameraPose& frame_camera,
                                                const EmptyViewParams& params) {
  std::vector<cv::Rect> out;
  if (empty.bgr.empty() || frame_bgr.empty() || empty.bgr.type() != CV_8UC3 ||
      frame_bgr.type() != CV_8UC3)
    return out;
  const geom::Intrinsics& ke = empty.camera.intrinsics;
  const geom::Intrinsics& kf = frame_camera.intrinsics;
  // For every pixel of the empty view, the frame's pixel that saw the same direction. The camera
  // turns about its optical centre, so any range along the ray gives the same pixel.
  const geom::Rigid3 frame_from_ldv =
      geom::ldv_from_camera(rig, frame_camera.pan_rad, frame_camera.tilt_rad).inverse();
  cv::Mat map_x(empty.bgr.size(), CV_32F), map_y(empty.bgr.size(), CV_32F);
  cv::Mat valid = cv::Mat::zeros(empty.bgr.size(), CV_8U);
  for (int v = 0; v < empty.bgr.rows; ++v) {
    for (int u = 0; u < empty.bgr.cols; ++u) {
      const geom::Ray3 ray = geom::camera_ray_in_ldv(rig, ke, empty.camera.pan_rad,
                                                     empty.camera.tilt_rad, Eigen::Vector2d(u, v));
      const auto px = geom::project(kf, frame_from_ldv * (ray.origin + 10.0 * ray.direction));
      map_x.at<float>(v, u) = px ? static_cast<float>(px->x()) : -1e4f;
      map_y.at<float>(v, u) = px ? static_cast<float>(px->y()) : -1e4f;
      valid.at<std::uint8_t>(v, u) =
          px && geom::in_image(kf, *px, 1.0) ? std::uint8_t{255} : std::uint8_t{0};
    }
  }
  if (cv::countNonZero(valid) == 0) return out;
  // The frame, seen at the empty view's coarser pixels: blurred over the footprint of one of them.
  const double scale = kf.mean_focal_px() / ke.mean_focal_px();
  // Into a buffer of its own: a cv::Mat header copied from the frame would share its pixels, and
  // the blur would write into the caller's frame (the mission segments that frame next).
  cv::Mat frame;
  if (scale > 1.2)
    cv::GaussianBlur(frame_bgr, frame, cv::Size(), 0.45 * scale);
  else
    frame = frame_bgr;
  cv::Mat warped;
  cv::remap(frame, warped, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  const cv::Mat k3 = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::Mat lo, hi;
  cv::erode(empty.bgr, lo, k3);
  cv::dilate(empty.bgr, hi, k3);
  cv::Mat above, below, diff;
  cv::subtract(warped, hi, above);  // saturating: 0 where within the neighbourhood's range
  cv::subtract(lo, warped, below);
  cv::max(above, below, diff);
  cv::Mat changed = changed_in_any_channel(diff, params.changed_grey_levels);
  cv::erode(valid, valid, k3);
  changed &= valid;
  cv::morphologyEx(changed, changed, cv::MORPH_OPEN, k3);
  cv::dilate(changed, changed, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(changed, labels, stats, centroids, 8, CV_32S);
  for (int i = 1; i < n; ++i) {
    const int x = stats.at<int>(i, cv::CC_STAT_LEFT), y = stats.at<int>(i, cv::CC_STAT_TOP);
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    // The dilation added about 2 px around each region: judge the area without it.
    if (stats.at<int>(i, cv::CC_STAT_AREA) - 2 * (w + h) < params.min_area_px) continue;
    // The region's outline in the frame: its border's pixels mapped there (a projective map
    // with a little distortion, so the border is enough).
    double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
    const auto add = [&](int u, int v) {
      const float fu = map_x.at<float>(v, u), fv = map_y.at<float>(v, u);
      if (fu < -1e3f) return;
      u0 = std::min<double>(u0, fu), v0 = std::min<double>(v0, fv);
      u1 = std::max<double>(u1, fu), v1 = std::max<double>(v1, fv);
    };
    for (int u = x; u < x + w; ++u) add(u, y), add(u, y + h - 1);
    for (int v = y; v < y + h; ++v) add(x, v), add(x + w - 1, v);
    if (u0 > u1) continue;
    const cv::Rect r = cv::Rect(cv::Point(int(std::floor(u0)), int(std::floor(v0))),
                                cv::Point(int(std::ceil(u1)) + 1, int(std::ceil(v1)) + 1)) &
                       cv::Rect(0, 0, frame_bgr.cols, frame_bgr.rows);
    if (!r.empty()) out.push_back(r);
  }
  return out;
}

}  // namespace ldv::control
