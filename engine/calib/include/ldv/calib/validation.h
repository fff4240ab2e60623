#pragma once
// Validation of a calibration (paper Section VI.A): the plane experiment (a whiteboard, many laser
// points triangulated, a plane fitted, the mean distance of the points from it) and depth-error
// statistics against reference distances.
#include <Eigen/Core>
#include <vector>

namespace ldv::calib {

struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset_m = 0.0;        // normal . p = offset
  double mean_abs_error_m = 0;  // the paper's "average distance of these points to the plane"
  double rms_error_m = 0;
  double max_abs_error_m = 0;
  std::vector<double> signed_errors_m;
  bool ok = false;
};

// Total least squares plane through >= 3 points.
PlaneFit fit_plane(const std::vector<Eigen::Vector3d>& points);

struct DepthErrorStats {
  int count = 0;
  double rms_m = 0, mean_m = 0, max_abs_m = 0;
};

// Statistics of estimate - reference (equal-length vectors).
DepthErrorStats depth_error_stats(const std::vector<double>& estimate_m,
                                  const std::vector<double>& reference_m);

}  // namespace ldv::calib
