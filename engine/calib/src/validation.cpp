#include "ldv/calib/validation.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace ldv::calib {

PlaneFit fit_plane(const std::vector<Eigen::Vector3d>& points) {
  PlaneFit f;
  if (points.size() < 3) return f;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  f.normal = es.eigenvectors().col(0);  // smallest eigenvalue
  f.offset_m = f.normal.dot(mean);
  double s_abs = 0, s2 = 0;
  for (const auto& p : points) {
    const double e = f.normal.dot(p) - f.offset_m;
    f.signed_errors_m.push_back(e);
    s_abs += std::abs(e);
    s2 += e * e;
    f.max_abs_error_m = std::max(f.max_abs_error_m, std::abs(e));
  }
  f.mean_abs_error_m = s_abs / static_cast<double>(points.size());
  f.rms_error_m = std::sqrt(s2 / static_cast<double>(points.size()));
  f.ok = es.eigenvalues()(1) > 1e-12;  // not collinear
  return f;
}

DepthErrorStats depth_error_stats(const std::vector<double>& est, const std::vector<double>& ref) {
  DepthErrorStats s;
  const size_t n = std::min(est.size(), ref.size());
  double s1 = 0, s2 = 0;
  for (size_t i = 0; i < n; ++i) {
    const double e = est[i] - ref[i];
    s1 += e;
    s2 += e * e;
    s.max_abs_m = std::max(s.max_abs_m, std::abs(e));
  }
  s.count = static_cast<int>(n);
  if (n > 0) {
    s.mean_m = s1 / static_cast<double>(n);
    s.rms_m = std::sqrt(s2 / static_cast<double>(n));
  }
  return s;
}

}  // namespace ldv::calib
