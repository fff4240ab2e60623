#pragma once
// The simulated PTU-D46 carrying the mirror. Every call costs a serial round trip of device time;
// moves start at once and follow a trapezoidal profile (speed, acceleration) that the World
// samples, so the beam is known during slews; await_motion waits until arrival + settle. Positions
// are quantised to the device's counts; out-of-limit targets are refused with out_of_range.
#include <memory>

#include "ldv/devices/clock.h"
#include "ldv/devices/pan_tilt_unit.h"
#include "ldv/sim/world.h"

namespace ldv::sim {

class SimPanTiltUnit final : public PanTiltUnit {
 public:
  SimPanTiltUnit(std::shared_ptr<World> world, std::shared_ptr<Clock> clock);

  std::string name() const override { return "simulated PTU-D46"; }
  Result<PtuLimits> limits() override;
  Status move_to(double pan_rad, double tilt_rad) override;
  Status move_by(double delta_pan_rad, double delta_tilt_rad) override;
  Status set_speed(double pan_rad_s, double tilt_rad_s) override;
  Status await_motion(double timeout_s = 10.0) override;
  Status halt() override;
  Result<geom::PanTilt> position() override;

  // Not part of the interface: the current slew (for safety checks in benchmarks/tests).
  PtuMotion motion() const { return world_->ptu_motion(); }
  double quantise(double angle_rad) const;

 private:
  std::shared_ptr<World> world_;
  std::shared_ptr<Clock> clock_;
  PtuParams params_;
  std::mutex mutex_;
  geom::PanTilt commanded_;  // quantised
  double pan_speed_rad_s_;
  double tilt_speed_rad_s_;
};

}  // namespace ldv::sim
