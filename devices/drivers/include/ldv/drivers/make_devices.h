#pragma once
// The device-set factory: what the engine, the CLI and the benchmarks call to get their devices.
// Per device (DeviceConfig): sim -> the simulated device itself; emulated -> an emulator backed by
// the simulated device, served on a pseudo-terminal or loopback socket, with the real driver
// connected to it; real -> the real driver on the configured serial port or address.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ldv/devices/device_set.h"
#include "ldv/drivers/device_config.h"
#include "ldv/drivers/emulators/emulator.h"
#include "ldv/drivers/link.h"
#include "ldv/drivers/polytec_vibrometer.h"
#include "ldv/drivers/ptu_driver.h"
#include "ldv/drivers/visca_camera.h"

namespace ldv::drivers {

struct FactoryHooks {
  // Builds the simulated devices on the given clock (needed by sim and emulated devices). If
  // empty, the simulator linked into this build is used with config.scene and config.seed.
  std::function<Result<DeviceSet>(const DeviceConfig&, std::shared_ptr<Clock>)> make_sim;
  // Opens the real velocity input (PortAudio lives in the audio layer, above this one). Needed
  // only when velocity.mode is real.
  std::function<Result<std::shared_ptr<VelocitySource>>(const VelocityConfig&,
                                                        std::shared_ptr<Clock>)>
      make_real_velocity;
};

using SimHook = std::function<Result<DeviceSet>(const DeviceConfig&, std::shared_ptr<Clock>)>;
// The simulator linked into this build (ldv::sim::make_sim_devices_from_scene on config.scene
// and config.seed), or an empty function if this build has no simulator.
SimHook default_sim_hook();

// Everything behind an emulated or real device set, for the probe and the benchmarks.
struct DeviceRig {
  DeviceSet devices;  // what the engine uses
  DeviceSet sim;      // the simulated devices (backing the emulators), if any
  std::vector<std::shared_ptr<Emulator>> emulators;
  // The drivers (null for simulated devices); the same objects as in `devices`.
  std::shared_ptr<PtuDriver> ptu_driver;
  std::shared_ptr<ViscaCamera> camera_driver;
  std::shared_ptr<PolytecVibrometer> ldv_driver;

  ~DeviceRig();  // drivers close first, then emulators stop, then the simulator goes
  LinkStats total_link_stats() const;
  std::uint64_t faults_injected() const;
};

Result<std::shared_ptr<DeviceRig>> make_device_rig(const DeviceConfig& config,
                                                   const FactoryHooks& hooks = {});

// The DeviceSet alone; every pointer in it keeps the whole rig (emulators included) alive.
Result<DeviceSet> make_devices(const DeviceConfig& config, const FactoryHooks& hooks = {});

// `ldv-engine devices probe`: connect to each device on its own and report what answered.
struct ProbeReport {
  std::string device;    // ptu, camera, ldv, velocity
  std::string mode;      // sim, emulated, real
  std::string endpoint;  // transport description
  bool ok = false;
  std::string status;                                      // "ok" or the error
  std::vector<std::pair<std::string, std::string>> facts;  // version, limits, ranges...
  LinkStats link;
  double connect_s = 0.0;  // real seconds to connect and read the parameters
};
std::vector<ProbeReport> probe_devices(const DeviceConfig& config, const FactoryHooks& hooks = {});

}  // namespace ldv::drivers
