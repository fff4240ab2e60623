#pragma once
// The automatic mission (ldv_control::run_mission) on the simulated devices of a scene, with the
// simulator's truth put beside each measurement afterwards: shared by `ldv-engine mission` and
// `ldv-bench mission`. The mission itself never sees the truth; it is read only once the mission
// has returned.
// With a device configuration file (devices_config) the mission talks to what the file names:
// for emulated devices the real drivers over a pseudo-terminal or loopback socket to emulators
// backed by the same simulated world; the truth is still read from that world (the simulated
// devices behind the emulators), never through the drivers.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ldv/control/mission.h"
#include "ldv/devices/status.h"

namespace ldv::app {

struct SimMissionConfig {
  std::string scene = "corridor";  // file or name in assets/scenes/
  std::uint64_t seed = 1;
  control::MissionOptions mission;
  std::string calibration_path;  // empty: the scene rig's dev calibration
  std::string audio_wav_path;    // empty: no audio written
  bool log_to_stderr = false;    // the mission's log and phases, with device time
  // Device configuration file (ldv::drivers::load_device_config: JSON as in
  // assets/devices/emulated.json). Empty: the simulated devices directly. Its sim and emulated
  // devices are backed by the simulator on `scene` and `seed` unless the flags below ask for the
  // file's own scene and seed.
  std::string devices_config;
  bool scene_from_devices = false, seed_from_devices = false;
};

// What the mission talked to, for the report.
struct MissionDevices {
  std::string source = "simulator";  // "simulator" or the configuration file
  std::string ptu = "sim", camera = "sim", ldv = "sim", velocity = "sim";  // mode: endpoint
  std::string scene;
  std::uint64_t seed = 0;
  bool fast_clock = true;
  std::string link_stats;  // the drivers' request / retry / recovery counts
  std::uint64_t faults_injected = 0;
};

struct CandidateTruth {
  bool hit = false;
  std::string surface;            // what the beam truly hit at the candidate's PTU angles
  double distance_m = 0;          // true focus distance
  double best_focus_step = 0;     // true best step
  double best_level = 0;          // true level at best focus at this spot (its speckle)
  double mean_level_at_best = 0;  // expected level at best focus (no speckle): the ranking truth
};

struct SimMissionResult {
  control::MissionReport report;
  std::vector<std::vector<CandidateTruth>> truth;  // per selection, per candidate
  int truly_best_first = -1;  // first selection: the candidate with the highest expected level
  bool chose_truly_best_first = false;
  std::string calibration_source;
  std::uint64_t audio_frames = 0;
  MissionDevices devices;
  double real_s = 0;  // wall-clock seconds the mission took
};

// Throws nothing; bad scene or calibration files come back as errors naming the file.
Result<SimMissionResult> run_sim_mission(const SimMissionConfig& config);

nlohmann::json to_json(const SimMissionResult& result);
// Table 4 in the paper's layout (label, surface, distance, step, level, then the truth).
std::string table4_markdown(const SimMissionResult& result);

}  // namespace ldv::app
