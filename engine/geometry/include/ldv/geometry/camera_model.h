#pragma once
// Pinhole camera with two-term radial distortion, and the PTZ camera's intrinsics as a function of
// its zoom position (a calibrated table with interpolation). Pixel coordinates: (0,0) is the centre
// of the top-left pixel, x right, y down; camera frame: OpenCV's (x right, y down, z forward).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace ldv::geom {

struct Intrinsics {
  double fx_px = 1000.0;
  double fy_px = 1000.0;
  double cx_px = 319.5;
  double cy_px = 239.5;
  double k1 = 0.0;  // radial distortion on normalised coordinates: x_d = x (1 + k1 r^2 + k2 r^4)
  double k2 = 0.0;
  int width_px = 640;
  int height_px = 480;

  double mean_focal_px() const { return 0.5 * (fx_px + fy_px); }
};

// Project a point in the camera frame. Empty when the point is behind (or on) the image plane.
std::optional<Eigen::Vector2d> project(const Intrinsics& k, const Eigen::Vector3d& point_in_camera);

// Unit ray direction in the camera frame for a (distorted) pixel; distortion is inverted
// iteratively.
Eigen::Vector3d unproject(const Intrinsics& k, const Eigen::Vector2d& pixel);

bool in_image(const Intrinsics& k, const Eigen::Vector2d& pixel, double margin_px = 0.0);

// One calibrated zoom setting.
struct ZoomIntrinsics {
  int zoom_position = 0;  // the camera's own zoom units (VISCA: 0x0000 wide .. 0x4000 tele)
  Intrinsics intrinsics;
  double reprojection_rms_px = 0.0;
};

// Intrinsics for any zoom position from a table of calibrated ones: focal lengths interpolate
// linearly in log(f) (zoom lenses are close to exponential in zoom position), the principal point
// and distortion linearly. Outside the table the nearest entry is used.
class ZoomIntrinsicsTable {
 public:
  ZoomIntrinsicsTable() = default;
  explicit ZoomIntrinsicsTable(std::vector<ZoomIntrinsics> entries);

  bool empty() const { return entries_.empty(); }
  const std::vector<ZoomIntrinsics>& entries() const { return entries_; }
  Intrinsics at(int zoom_position) const;
  void add(const ZoomIntrinsics& entry);

 private:
  std::vector<ZoomIntrinsics> entries_;  // sorted by zoom_position, unique
};

}  // namespace ldv::geom
