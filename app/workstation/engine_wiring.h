#pragma once
// Chooses what the workstation talks to: ldv_control's engine on the simulated scene (or configured
// devices), or the demo link when asked for (--demo) or when the engine cannot be built here.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ldv/ui/engine_link.h"

namespace ldv::app {

struct EngineOptions {
  std::string scene = "assets/scenes/corridor.json";
  // Device configuration file (JSON, docs/devices.md; e.g. assets/devices/emulated.json: the real
  // drivers talking to emulators backed by the simulated scene). Empty: simulated devices. Its
  // clock setting is replaced by real_time below (the UI runs in real time).
  std::string devices_config;
  bool scene_given = false;  // --scene given: it overrides the device file's scene
  std::string calibration;   // empty: the scene's own calibration
  bool demo = false;         // use the demo link instead of the engine
  bool lockstep = false;     // demo only: one engine tick per UI frame (scripted tests)
  bool real_time = true;
  // Injected device faults, "DEVICE:KIND:START_S:DURATION_S" in device time (devices: camera, ptu,
  // ldv, velocity; kinds: ldv/devices/fault_injection.h, e.g. "ldv:disconnect:1:3"), wrapped
  // around whichever devices run: for trying out and testing how the UI shows device trouble.
  std::vector<std::string> faults;
  // Live audio output: "auto" (PortAudio, else the null sink), "portaudio" or "null".
  std::string audio = "auto";
};

struct EngineHandle {
  std::unique_ptr<ui::EngineLink> link;
  std::string description;  // shown in the window title and the log
  std::string error;        // why the engine is not running (link is then null)
  // Called once per UI frame before latest(); advances lockstep links.
  std::function<void()> on_frame;
};

EngineHandle start_engine(const EngineOptions& options);

}  // namespace ldv::app
