#pragma once
// The pan-tilt unit that carries the mirror. Moves start and return at once; await_motion() waits
// for the end of the slew, so the engine can check a slew's path before starting it.
#include <string>

#include "ldv/devices/status.h"
#include "ldv/geometry/pointing.h"

namespace ldv {

struct PtuLimits {
  double pan_min_rad = -2.7, pan_max_rad = 2.7;
  double tilt_min_rad = -0.8, tilt_max_rad = 0.5;
  double pan_resolution_rad = 0.0;  // one position count (read from the device)
  double tilt_resolution_rad = 0.0;
  double max_speed_rad_s = 1.0;
};

class PanTiltUnit {
 public:
  virtual ~PanTiltUnit() = default;
  virtual std::string name() const = 0;
  virtual Result<PtuLimits> limits() = 0;
  // Absolute move; targets outside the limits are refused with out_of_range before anything moves.
  virtual Status move_to(double pan_rad, double tilt_rad) = 0;
  // Relative move from the commanded position.
  virtual Status move_by(double delta_pan_rad, double delta_tilt_rad) = 0;
  virtual Status set_speed(double pan_rad_s, double tilt_rad_s) = 0;
  virtual Status await_motion(double timeout_s = 10.0) = 0;
  virtual Status halt() = 0;
  // Current (not commanded) position, quantised to the device's counts.
  virtual Result<geom::PanTilt> position() = 0;
};

}  // namespace ldv
