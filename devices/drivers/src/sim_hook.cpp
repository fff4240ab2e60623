// The default simulator hook, compiled in only when ldv_sim is part of the build (CMake links it
// into ldv_drivers then). The emulators are the only users of the simulator in this library.
#include <exception>

#include "ldv/drivers/make_devices.h"

#if __has_include("ldv/sim/sim_devices.h")
#include "ldv/sim/sim_devices.h"
#define LDV_DRIVERS_HAVE_SIM 1
#endif

namespace ldv::drivers {

SimHook default_sim_hook() {
#ifdef LDV_DRIVERS_HAVE_SIM
  return [](const DeviceConfig& c, std::shared_ptr<Clock> clock) -> Result<DeviceSet> {
    try {
      DeviceSet s = sim::make_sim_devices_from_scene(c.scene, clock, c.seed);
      if (!s.clock) s.clock = clock;
      return s;
    } catch (const std::exception& e) {
      return Status(StatusCode::invalid_argument, c.source + ": simulator: " + e.what());
    }
  };
#else
  return {};
#endif
}

}  // namespace ldv::drivers
