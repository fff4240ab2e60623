#pragma once
// The four devices and their shared clock, as handed to the engine. Whether each device is
// simulated, emulated or real is a configuration choice made by the factory that fills this in.
#include <memory>

#include "ldv/devices/clock.h"
#include "ldv/devices/pan_tilt_unit.h"
#include "ldv/devices/ptz_camera.h"
#include "ldv/devices/velocity_source.h"
#include "ldv/devices/vibrometer.h"

namespace ldv {

struct DeviceSet {
  std::shared_ptr<Clock> clock;
  std::shared_ptr<PtzCamera> camera;
  std::shared_ptr<PanTiltUnit> ptu;
  std::shared_ptr<Vibrometer> ldv;
  std::shared_ptr<VelocitySource> velocity;

  bool complete() const { return clock && camera && ptu && ldv && velocity; }
};

}  // namespace ldv
