#include "engine_wiring.h"

#include <cmath>
#include <exception>
#include <functional>
#include <sstream>

#include "audio_output.h"
#include "ldv/ui/demo_link.h"

#if __has_include("ldv/control/engine.h") && __has_include(                  \
                                                 "ldv/sim/sim_devices.h") && \
                                                 __has_include("ldv/calib/calibration_file.h")
#define LDV_WORKSTATION_HAS_ENGINE 1
#include "ldv/calib/calibration_file.h"
#include "ldv/calib/sim_operator.h"
#include "ldv/control/engine.h"
#include "ldv/control/engine_wizard.h"
#include "ldv/devices/clock.h"
#include "ldv/devices/fault_injection.h"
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
                   geom::RigCalibration calibration, std::shared_ptr<void> keep_alive = {},
                   control::AudioSinkFactory audio_sink = {})
      : world_(std::move(world)),
        keep_alive_(std::move(keep_alive)),
        engine_(std::move(devices), std::move(calibration),
                with_audio(engine_options(world_), std::move(audio_sink))) {
    engine_.start();
  }
  ~EngineThreadLink() override { engine_.stop(); }
  control::SnapshotPtr latest() override { return engine_.snapshot(); }

  // The calibration wizard on a simulated lab: the lab's board, zooms and rig drawing, and the
  // simulator's hands (calib::sim_harness) placing the board and aiming the camera before an
  // Accept, since nobody can hold a board in front of a simulated camera. The engine itself only
  // sees device readings; other scenes get the engine's default wizard (no hands).
  static control::EngineOptions engine_options(const std::shared_ptr<sim::World>& world) {
    control::EngineOptions o;
    if (!world || world->scene().name != "lab") return o;
    auto setup = std::make_shared<control::WizardSetup>();
    setup->procedure.wizard = calib::sim_harness::lab_wizard_config(*world, 1);
    setup->assist = std::make_shared<calib::sim_harness::SimOperator>(world);
    setup->assist_name = "the simulator";
    o.wizard = setup;
    return o;
  }
  void push(control::Command command) override { engine_.push(std::move(command)); }
  // Where the engine's live audio plays (audio_output.h).
  static control::EngineOptions with_audio(control::EngineOptions o,
                                           control::AudioSinkFactory audio_sink) {
    o.audio_sink = std::move(audio_sink);
    return o;
  }

 private:
  std::shared_ptr<sim::World> world_;  // keeps the simulated devices' world alive
  std::shared_ptr<void> keep_alive_;   // drivers, emulators and the simulator behind them
  control::Engine engine_;             // declared last: stops before the devices go
};

// "DEVICE:KIND:START:DURATION" -> a fault event; "" on success, else what is wrong.
std::string parse_fault(const std::string& spec, FaultEvent& e) {
  std::vector<std::string> f;
  std::stringstream in(spec);
  for (std::string part; std::getline(in, part, ':');) f.push_back(part);
  if (f.size() != 4) return "--fault '" + spec + "': expected DEVICE:KIND:START_S:DURATION_S";
  bool device = false, kind = false;
  for (auto d : {FaultDevice::camera, FaultDevice::ptu, FaultDevice::ldv, FaultDevice::velocity})
    if (f[0] == to_string(d)) e.device = d, device = true;
  if (!device) return "--fault '" + spec + "': unknown device '" + f[0] + "'";
  for (auto k : fault_kinds_for(e.device))
    if (f[1] == to_string(k)) e.kind = k, kind = true;
  if (!kind) return "--fault '" + spec + "': '" + f[1] + "' is not a fault of " + f[0];
  try {
    std::size_t n1 = 0, n2 = 0;
    e.start_s = std::stod(f[2], &n1);
    e.duration_s = std::stod(f[3], &n2);
    if (n1 != f[2].size() || n2 != f[3].size() || !(e.start_s >= 0) || !(e.duration_s > 0) ||
        !std::isfinite(e.start_s) || !std::isfinite(e.duration_s))
      throw std::invalid_argument("range");
  } catch (const std::exception&) {
    return "--fault '" + spec + "': START_S >= 0 and DURATION_S > 0 must be numbers";
  }
  return {};
}

// The devices behind fault-injecting wrappers when faults were asked for.
Result<DeviceSet> maybe_with_faults(const EngineOptions& options, DeviceSet devices) {
  if (options.faults.empty()) return devices;
  std::vector<FaultEvent> plan;
  for (const auto& spec : options.faults) {
    FaultEvent e;
    if (auto error = parse_fault(spec, e); !error.empty())
      return Status(StatusCode::invalid_argument, error);
    plan.push_back(e);
  }
  // The plan starts at the devices' current time, so START_S counts from start-up.
  const double now = devices.clock->now_s();
  for (auto& e : plan) e.start_s += now;
  return with_faults(devices, std::make_shared<FaultInjector>(devices.clock, std::move(plan)));
}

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
  auto devices = maybe_with_faults(options, r->devices);
  if (!devices) return devices.status().to_string();
  h.link = std::make_unique<EngineThreadLink>(world, std::move(*devices), std::move(*calibration),
                                              r, workstation_audio_sink(options.audio));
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
    auto faulty = maybe_with_faults(options, std::move(devices));
    if (!faulty) return faulty.status().to_string();
    h.link = std::make_unique<EngineThreadLink>(world, std::move(*faulty), std::move(calibration),
                                                nullptr, workstation_audio_sink(options.audio));
    return {};
  } catch (const std::exception& e) {
    return std::string("cannot start the engine: ") + e.what();
  }
}
#endif

// No engine: the operator sees why (status bar, live view, event log) and commands go nowhere.
// Not the demo link: fabricated pictures after a bad --scene or --calibration would look like a
// working rig.
class NoEngineLink final : public ui::EngineLink {
 public:
  control::SnapshotPtr latest() override { return nullptr; }
  void push(control::Command) override {}
};

}  // namespace

EngineHandle start_engine(const EngineOptions& options) {
  EngineHandle h;
  if (!options.demo) {
#ifdef LDV_WORKSTATION_HAS_ENGINE
    h.error = start_real_engine(options, h);
    if (h.error.empty()) return h;
    h.link = std::make_unique<NoEngineLink>();
    h.description = "no engine";
    return h;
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
