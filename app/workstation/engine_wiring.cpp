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
#if __has_include("ldv/drivers/make_devices.h")
#define LDV_WORKSTATION_HAS_DRIVERS 1
#include "ldv/drivers/make_devices.h"
#endif
#endif

namespace ldv::app {
namespace {

#ifdef LDV_WORKSTATION_HAS_ENGINE
// The engine thread behind the UI's EngineLink: latest() loads the published snapshot, push()
// enqueues; neither waits on a device.
class EngineThreadLink final : public ui::EngineLink {
 public:
  EngineThreadLink(std::shared_ptr<sim::World> world, DeviceSet devices,
                   geom::RigCalibration calibration, std::shared_ptr<void> keep_alive = {})
      : world_(std::move(world)),
        keep_alive_(std::move(keep_alive)),
        engine_(std::move(devices), std::move(calibration)) {
    engine_.start();
  }
  ~EngineThreadLink() override { engine_.stop(); }
  control::SnapshotPtr latest() override { return engine_.snapshot(); }
  void push(control::Command command) override { engine_.push(std::move(command)); }

 private:
  std::shared_ptr<sim::World> world_;  // keeps the simulated devices' world alive
  std::shared_ptr<void> keep_alive_;   // drivers, emulators and the simulator behind them
  control::Engine engine_;             // declared last: stops before the devices go
};

Result<geom::RigCalibration> calibration_for(const EngineOptions& options,
                                             const std::shared_ptr<sim::World>& world) {
  if (!options.calibration.empty()) return calib::load_calibration(options.calibration);
  if (!world)
    return Status(StatusCode::invalid_argument,
                  "no simulated scene behind these devices: give --calibration FILE");
  return sim::dev_calibration_from_scene(*world);
}

#ifdef LDV_WORKSTATION_HAS_DRIVERS
// The devices a configuration file names (emulated: the real drivers and the emulators backed by
// the simulated scene), the engine on them.
std::string start_configured_engine(const EngineOptions& options, EngineHandle& h) {
  auto config = drivers::load_device_config(options.devices_config);
  if (!config) return config.status().to_string();
  if (options.scene_given || config->scene.empty()) config->scene = options.scene;
  config->fast_clock = !options.real_time;
  std::shared_ptr<sim::World> world;
  drivers::FactoryHooks hooks;
  hooks.make_sim = [&world](const drivers::DeviceConfig& c,
                            std::shared_ptr<Clock> clock) -> Result<DeviceSet> {
    try {
      return sim::make_sim_devices_from_scene(sim::scene_path(c.scene), clock, c.seed, &world);
    } catch (const std::exception& e) {
      return Status(StatusCode::invalid_argument, c.source + ": scene: " + e.what());
    }
  };
  auto rig = drivers::make_device_rig(*config, hooks);
  if (!rig) return rig.status().to_string();
  auto calibration = calibration_for(options, world);
  if (!calibration) return calibration.status().to_string();
  std::shared_ptr<drivers::DeviceRig> r = *rig;
  auto endpoint = [](const auto& driver) {
    return driver ? driver->transport_description() : std::string("sim");
  };
  h.description = "engine on " + options.devices_config + " (PTU " + endpoint(r->ptu_driver) +
                  ", camera " + endpoint(r->camera_driver) + ", LDV " + endpoint(r->ldv_driver) +
                  (world ? "; world " + config->scene : std::string()) +
                  "; calibration: " + calibration->source + ")";
  h.link = std::make_unique<EngineThreadLink>(world, r->devices, std::move(*calibration), r);
  return {};
}
#endif

std::string start_real_engine(const EngineOptions& options, EngineHandle& h) {
  if (!options.devices_config.empty()) {
#ifdef LDV_WORKSTATION_HAS_DRIVERS
    try {
      return start_configured_engine(options, h);
    } catch (const std::exception& e) {
      return std::string("cannot start the engine on ") + options.devices_config + ": " + e.what();
    }
#else
    return "--devices needs ldv_drivers, which this build does not have";
#endif
  }
  try {
    std::shared_ptr<sim::World> world;
    auto clock = make_clock(!options.real_time);
    DeviceSet devices = sim::make_sim_devices_from_scene(options.scene, clock, 1, &world);
    if (!devices.complete() || !world)
      return "simulated devices for '" + options.scene + "' are incomplete";
    auto loaded = calibration_for(options, world);
    if (!loaded) return loaded.status().to_string();
    geom::RigCalibration calibration = std::move(*loaded);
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
