#include "ldv/geometry/focus_law.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ldv::geom {

double FocusLaw::step_for_distance(double distance_m) const {
  const double inv = 1.0 / lens_focal_m - 1.0 / distance_m;
  if (!(inv > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return (std::log(1.0 / inv) - b) / a;
}

double FocusLaw::distance_for_step(double step) const {
  const double image_distance_m = std::exp(a * step + b);
  const double inv = 1.0 / lens_focal_m - 1.0 / image_distance_m;
  if (!(inv > 0.0)) {
    // d <= f_L: the object would be at or beyond infinity.
    return std::numeric_limits<double>::infinity();
  }
  return 1.0 / inv;
}

double FocusLaw::dstep_ddistance(double distance_m) const {
  const double inv = 1.0 / lens_focal_m - 1.0 / distance_m;
  return -1.0 / (a * distance_m * distance_m * inv);
}

double FocusLaw::search_offset_steps(double distance_m, double angular_error_rad,
                                     double baseline_m) const {
  const double inv = 1.0 / lens_focal_m - 1.0 / distance_m;
  return angular_error_rad / (std::abs(a) * baseline_m * inv);
}

int FocusLaw::clamp_step(double step) const {
  if (!std::isfinite(step)) return step > 0 ? max_step : min_step;
  return std::clamp(static_cast<int>(std::lround(step)), min_step, max_step);
}

}  // namespace ldv::geom
