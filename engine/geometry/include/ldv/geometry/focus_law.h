#pragma once
// LDV focus step versus distance (eqs. 11-14). Thin lens 1/D + 1/d = 1/f_L (eq. 11), image
// distance d = exp(a S + b) (eq. 12), hence S(D) = (ln(1 / (1/f_L - 1/D)) - b) / a (eq. 13).
// Defaults: the least-squares fit of the paper's Table 2 and Fig. 4 (NOTES section 4); the paper's
// printed pair lost its signs in extraction and cannot be used as printed.
namespace ldv::geom {

struct FocusLaw {
  double a = -4.721e-5;       // per step
  double b = -1.4685;         // ln(metres)
  double lens_focal_m = 0.2;  // f_L of the OFV-SLR lens
  int min_step = 0;
  int max_step = 3300;

  // Distances at or inside the focal length cannot be focused; they return NaN.
  double step_for_distance(double distance_m) const;
  double distance_for_step(double step) const;  // +inf at and beyond the step focused at infinity
  double dstep_ddistance(double distance_m) const;
  // Eq. 14: the step uncertainty that a distance uncertainty of D^2 dtheta / B maps to.
  double search_offset_steps(double distance_m, double angular_error_rad, double baseline_m) const;
  int clamp_step(double step) const;
};

}  // namespace ldv::geom
