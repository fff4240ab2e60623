#pragma once
// Engine -> UI: an immutable snapshot, published once per engine tick. The UI loads the latest one
// once per frame (std::atomic<std::shared_ptr<const Snapshot>>) and draws only from it.
// DRAFT CONTRACT (foundation): ldv_control owns and may extend it; keep the UI in step.
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ldv/control/commands.h"

namespace ldv::control {

struct Pixel {
  double x_px = 0, y_px = 0;
};

struct DeviceStates {
  std::string camera_status, ptu_status, ldv_status, audio_status;  // "ok" or the last error
  double ptz_pan_rad = 0, ptz_tilt_rad = 0;
  int ptz_zoom_position = 0;
  double ptu_pan_rad = 0, ptu_tilt_rad = 0;
  double ptu_pan_min_rad = 0, ptu_pan_max_rad = 0, ptu_tilt_min_rad = 0, ptu_tilt_max_rad = 0;
  int focus_step = 0, focus_min_step = 0, focus_max_step = 3300;
  int signal_level = 0, signal_full_scale = 512;
  bool laser_on = false;
  double velocity_range_mm_s_per_v = 1.0;
  bool autofocus_running = false;
  double autofocus_progress = 0.0;
};

struct Region {  // one segmentation region, for overlays
  int id = 0;
  std::vector<Pixel> outline;
  Pixel centroid;
  double area_px = 0;
};

struct Candidate {    // a surface near the person: Table 4's row
  std::string label;  // "L1", ...
  Pixel aim;          // pixel the laser is sent to
  std::optional<double> distance_m, distance_error_m;
  std::optional<int> focus_step, level;
  double score = 0;  // ranking before measurement
  bool measured = false, chosen = false;
};

struct Track {
  int id = 0;
  Pixel top_left, bottom_right;
};

struct FocusSample {
  int step = 0;
  int level = 0;
};

struct AudioView {
  double level_dbfs = -120, snr_db = 0;
  std::vector<float> waveform;     // last ~100 ms, enhanced audio, -1..1
  std::vector<float> spectrum_db;  // latest column, 0 .. Nyquist
  double spectrum_max_hz = 8000;
  bool playing = false, muted = false, recording = false;
  double volume = 1.0;
  std::string recording_path;
  double quality_estimate = 0;  // live intelligibility estimate, 0..1
};

struct WizardView {
  bool active = false;
  std::string step;               // "intrinsics", "extrinsics", "focus curve", "validation", "save"
  std::string instruction;        // what the operator must do next
  double progress = 0.0;          // 0..1 within the step
  std::vector<double> residuals;  // for the residual plot of the current step
  std::string last_error;
};

struct LogLine {
  double device_time_s = 0;
  std::string level;
  std::string text;
};

struct Snapshot {
  std::uint64_t tick = 0;
  double device_time_s = 0;
  double engine_ticks_per_s = 0;
  cv::Mat frame_bgr;  // shared, never written after publication
  std::uint64_t frame_sequence = 0;
  DeviceStates devices;
  std::vector<Region> regions;
  std::vector<Candidate> candidates;
  std::vector<Track> tracks;
  std::optional<Pixel> detected_spot, predicted_spot;
  std::vector<Pixel> epipolar_segment;
  std::vector<PixelRect> no_go_zones;
  std::optional<double> distance_m, distance_error_m;
  std::vector<FocusSample> focus_curve;
  bool automatic = false;
  std::string mission_phase;  // "idle", "detecting", "pointing", "focusing", "listening", ...
  AudioView audio;
  WizardView wizard;
  std::vector<LogLine> log;  // most recent last
};

using SnapshotPtr = std::shared_ptr<const Snapshot>;

}  // namespace ldv::control
