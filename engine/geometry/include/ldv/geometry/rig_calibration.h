#pragma once
// Everything the engine needs to know about the rig's geometry and optics, as estimated by
// calibration (ldv_calib reads and writes it as a versioned YAML file). The engine uses only this,
// never the simulator's true rig.
#include <string>

#include "ldv/geometry/camera_model.h"
#include "ldv/geometry/depth_error.h"
#include "ldv/geometry/focus_law.h"
#include "ldv/geometry/rig.h"

namespace ldv::geom {

struct RigCalibration {
  RigExtrinsics extrinsics;
  ZoomIntrinsicsTable intrinsics;    // per zoom position
  FocusLaw focus;                    // eq. 13 coefficients fitted to (distance, best step) pairs
  double spot_pixel_error_px = 0.5;  // dx used for error bars (eq. 9)
  double ptu_resolution_rad = 0.0;   // delta_PTU used for error bars (eq. 9)
  std::string source;  // where it came from: file path, "wizard", "scene rig (dev only)"

  // Error model for a spot seen at the given zoom with the given baseline (eq. 9).
  DepthErrorModel depth_error(int zoom_position, double baseline_m) const {
    DepthErrorModel m;
    m.pixel_error_px = spot_pixel_error_px;
    m.focal_px = intrinsics.empty() ? 1000.0 : intrinsics.at(zoom_position).mean_focal_px();
    m.ptu_resolution_rad = ptu_resolution_rad;
    m.baseline_m = baseline_m;
    return m;
  }
};

}  // namespace ldv::geom
