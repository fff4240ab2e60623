#pragma once
// Depth error of the camera/laser triangulation (eqs. 9-10): dD = D^2 dtheta / B with
// dtheta = dx / f + delta_PTU. Used as the error bar on every measured distance.
namespace ldv::geom {

struct DepthErrorModel {
  double pixel_error_px = 1.0;  // dx: spot localisation error
  double focal_px = 27450.0;    // f at the current zoom (paper: maximum zoom)
  double ptu_resolution_rad = 0.013 * 3.14159265358979323846 / 180.0;  // delta_PTU
  double baseline_m = 1.0;                                             // B: |O_C - O'_L|

  double angular_error_rad() const { return pixel_error_px / focal_px + ptu_resolution_rad; }
  double absolute_error_m(double distance_m) const {
    return distance_m * distance_m * angular_error_rad() / baseline_m;
  }
  double relative_error(double distance_m) const {
    return absolute_error_m(distance_m) / distance_m;
  }
};

}  // namespace ldv::geom
