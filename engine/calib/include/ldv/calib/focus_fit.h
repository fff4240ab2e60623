#pragma once
// Focus curve (eqs. 11-13): fit a, b of S(D) = (ln(1 / (1/f_L - 1/D)) - b) / a to (distance,
// best step) pairs from the vibrometer's own autofocus. Eq. 12 is linear in (a, b) for
// ln d = a S + b, which gives the start; Gauss-Newton then minimises the residuals in steps, the
// unit the focus search works in.
#include <string>
#include <vector>

#include "ldv/geometry/focus_law.h"

namespace ldv::calib {

struct FocusSample {
  double distance_m = 0.0;
  double best_step = 0.0;
};

struct FocusFit {
  geom::FocusLaw law;
  std::vector<double> residuals_steps;  // predicted - measured
  double rms_steps = 0.0, max_abs_steps = 0.0;
  std::string error;  // empty on success
  bool ok() const { return error.empty(); }
};

// Needs >= 2 samples beyond the lens focal length (the issue asks for six or more distances).
// `base` supplies f_L and the step range.
FocusFit fit_focus_law(const std::vector<FocusSample>& samples, const geom::FocusLaw& base = {});

}  // namespace ldv::calib
