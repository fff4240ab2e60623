#include "engine_wiring.h"

#include <exception>
#include <functional>

#include "ldv/ui/demo_link.h"

#if __has_include("ldv/control/engine.h") && __has_include(                  \
                                                 "ldv/sim/sim_devices.h") && \
                                                 __has_include("ldv/calib/calibration_file.h")
#define LDV_WORKSTATION_HAS_ENGINE 1
#include "ldv/calib/calibration_file.h"
#include "ldv/control/engine.h"
#include "ldv/devices/clock.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/truth.h"
#endif

namespace ldv::app {
namespace {

#ifdef LDV_WORKSTATION_HAS_ENGINE
// The engine thread behind the UI's EngineLink: latest() loads the published snapshot, push()
// enqueues; neither waits on a device.
class EngineThreadLink final : public ui::EngineLink {
 public:
  EngineThreadLink(std::shared_ptr<sim::World> world, DeviceSet devices,
                   geom::RigCalibration calibration)
      : world_(std::move(world)), engine_(std::move(devices), std::move(calibration)) {
    engine_.start();
  }
  ~EngineThreadLink() override { engine_.stop(); }
  control::SnapshotPtr latest() override { return engine_.snapshot(); }
  void push(control::Command command) override { engine_.push(std::move(command)); }

 private:
  std::shared_ptr<sim::World> world_;  // keeps the simulated devices' world alive
  control::Engine engine_;
};

std::string start_real_engine(const EngineOptions& options, EngineHandle& h) {
  if (!options.devices_config.empty()) {
    return "--devices is not wired into the workstation yet; use ldv-engine devices probe";
  }
  try {
    std::shared_ptr<sim::World> world;
    auto clock = make_clock(!options.real_time);
    DeviceSet devices = sim::make_sim_devices_from_scene(options.scene, clock, 1, &world);
    if (!devices.complete() || !world)
      return "simulated devices for '" + options.scene + "' are incomplete";
    geom::RigCalibration calibration;
    if (!options.calibration.empty()) {
      auto loaded = calib::load_calibration(options.calibration);
      if (!loaded) return loaded.status().to_string();
      calibration = *loaded;
    } else {
      calibration = sim::dev_calibration_from_scene(*world);
    }
    h.description = "engine on " + options.scene + " (calibration: " + calibration.source + ")";
    h.link = std::make_unique<EngineThreadLink>(world, std::move(devices), std::move(calibration));
    return {};
  } catch (const std::exception& e) {
    return std::string("cannot start the engine: ") + e.what();
  }
}
#endif

}  // namespace

EngineHandle start_engine(const EngineOptions& options) {
  EngineHandle h;
  if (!options.demo) {
#ifdef LDV_WORKSTATION_HAS_ENGINE
    h.error = start_real_engine(options, h);
    if (h.error.empty()) return h;
    h.error += "; starting the demo link instead";
#else
    h.error = "the engine (ldv_control) is not part of this build; starting the demo link instead";
#endif
  }
  auto demo = std::make_unique<ui::DemoLink>(!options.lockstep);
  if (options.lockstep) {
    ui::DemoLink* raw = demo.get();
    h.on_frame = [raw] { raw->step(); };
  }
  h.link = std::move(demo);
  h.description = "demo link (fabricated snapshots)";
  return h;
}

}  // namespace ldv::app
