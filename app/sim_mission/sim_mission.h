#pragma once
// The automatic mission (ldv_control::run_mission) on the simulated devices of a scene, with the
// simulator's truth put beside each measurement afterwards: shared by `ldv-engine mission` and
// `ldv-bench mission`. The mission itself never sees the truth; it is read only once the mission
// has returned.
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
};

// Throws nothing; bad scene or calibration files come back as errors naming the file.
Result<SimMissionResult> run_sim_mission(const SimMissionConfig& config);

nlohmann::json to_json(const SimMissionResult& result);
// Table 4 in the paper's layout (label, surface, distance, step, level, then the truth).
std::string table4_markdown(const SimMissionResult& result);

}  // namespace ldv::app
