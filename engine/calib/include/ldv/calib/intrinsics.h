#pragma once
// Intrinsics per zoom (Zhang's method via OpenCV): checkerboard corners with sub-pixel refinement,
// calibrateCamera per zoom setting, and the board's pose (solvePnP) that the extrinsic step needs.
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ldv/calib/extrinsics.h"
#include "ldv/geometry/camera_model.h"
#include "ldv/geometry/rotation.h"

namespace ldv::calib {

struct BoardSpec {
  int inner_cols = 9;  // inner corners along the board's x
  int inner_rows = 6;
  double square_m = 0.08;
  // Corner positions in the board frame (z = 0), row-major as findChessboardCorners orders them.
  std::vector<cv::Point3f> object_points() const;
};

struct BoardDetection {
  bool found = false;
  std::vector<cv::Point2f> corners_px;
};

// findChessboardCorners + cornerSubPix on a BGR or grey image.
BoardDetection detect_board(const cv::Mat& image, const BoardSpec& board);

struct ZoomCalibration {
  geom::ZoomIntrinsics entry;  // intrinsics and RMS reprojection error at this zoom
  int views = 0;
  std::vector<double> per_view_rms_px;
  // Standard deviation of the principal point from calibrateCamera (0 when it was held fixed).
  double cx_sigma_px = 0.0, cy_sigma_px = 0.0;
  std::string error;  // empty on success
  bool ok() const { return error.empty(); }
};

// calibrateCamera on the views of one zoom setting (two radial terms, no tangential terms, to
// match geom::Intrinsics). Needs at least 3 views with varied board orientations.
// With `principal_point_from`, the principal point is held at that calibration's (a narrow
// field of view cannot locate it: near-orthographic views trade it against the board poses).
ZoomCalibration calibrate_zoom(int zoom_position,
                               const std::vector<std::vector<cv::Point2f>>& views,
                               const BoardSpec& board, cv::Size image_size,
                               const geom::Intrinsics* principal_point_from = nullptr);

// One principal point for every zoom, as a PTZ zoom lens nearly keeps it (and as the extrinsic
// solve, which absorbs a principal-point error into the camera's rotation, needs: a point that
// moved between zooms would be a rotation the solve only sees at the zooms its boards used).
// The inverse-variance mean of the zooms that located it (their free-principal-point
// calibrations); every zoom is then calibrated again with it held. Empty when no zoom located it.
std::optional<Eigen::Vector2d> shared_principal_point(
    const std::vector<ZoomCalibration>& free_fits);

struct BoardPose {
  geom::Rigid3 camera_from_board;
  BoardPlane plane;  // in the camera frame
  double reprojection_rms_px = 0.0;
};

// solvePnP (iterative) of the detected corners with known intrinsics.
std::optional<BoardPose> estimate_board_pose(const std::vector<cv::Point2f>& corners_px,
                                             const BoardSpec& board, const geom::Intrinsics& k);

}  // namespace ldv::calib
