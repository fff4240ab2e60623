#include "ldv/calib/focus_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace ldv::calib {

FocusFit fit_focus_law(const std::vector<FocusSample>& samples, const geom::FocusLaw& base) {
  FocusFit fit;
  fit.law = base;
  const double fl = base.lens_focal_m;
  std::vector<double> ln_d, step;
  for (const FocusSample& s : samples) {
    if (!std::isfinite(s.distance_m) || !std::isfinite(s.best_step)) {
      fit.error = "focus fit: non-finite sample";
      return fit;
    }
    const double inv = 1.0 / fl - 1.0 / s.distance_m;
    if (!(inv > 0.0)) {
      fit.error = "focus fit: distance " + std::to_string(s.distance_m) +
                  " m is inside the lens focal length";
      return fit;
    }
    ln_d.push_back(std::log(1.0 / inv));
    step.push_back(s.best_step);
  }
  const int n = static_cast<int>(step.size());
  if (n < 2) {
    fit.error = "focus fit: needs at least 2 samples, got " + std::to_string(n);
    return fit;
  }
  if (*std::max_element(step.begin(), step.end()) - *std::min_element(step.begin(), step.end()) <
      1e-9) {
    fit.error = "focus fit: all samples at the same step";
    return fit;
  }
  // Linear start: ln d = a S + b.
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    a(i, 0) = step[i];
    a(i, 1) = 1.0;
    y(i) = ln_d[i];
  }
  Eigen::Vector2d ab = a.colPivHouseholderQr().solve(y);
  if (!(std::abs(ab(0)) > 0.0)) {
    fit.error = "focus fit: all samples at the same step";
    return fit;
  }
  // Gauss-Newton on r_i = (ln d_i - b) / a - S_i.
  for (int it = 0; it < 50; ++it) {
    Eigen::MatrixXd j(n, 2);
    Eigen::VectorXd r(n);
    for (int i = 0; i < n; ++i) {
      const double pred = (ln_d[i] - ab(1)) / ab(0);
      r(i) = pred - step[i];
      j(i, 0) = -pred / ab(0);
      j(i, 1) = -1.0 / ab(0);
    }
    const Eigen::Vector2d delta = j.colPivHouseholderQr().solve(-r);
    ab += delta;
    if (std::abs(delta(0)) < 1e-15 * std::abs(ab(0)) && std::abs(delta(1)) < 1e-12) break;
  }
  fit.law.a = ab(0);
  fit.law.b = ab(1);
  double s2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double r = fit.law.step_for_distance(samples[i].distance_m) - step[i];
    fit.residuals_steps.push_back(r);
    s2 += r * r;
    fit.max_abs_steps = std::max(fit.max_abs_steps, std::abs(r));
  }
  fit.rms_steps = std::sqrt(s2 / n);
  return fit;
}

}  // namespace ldv::calib
