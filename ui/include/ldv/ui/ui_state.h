#pragma once
// Everything the UI remembers between frames: view, overlay toggles, click mode and the operator's
// half-typed values. Engine state is never kept here; it comes from the snapshot each frame. One
// object owned by the Workstation, so no panel needs function-local static state.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "ldv/ui/frame_stats.h"
#include "ldv/ui/view_transform.h"

namespace ldv::ui {

enum class ClickMode { surface, seed, no_go, wizard_pick };
const char* to_string(ClickMode mode);

struct Overlays {
  bool regions = true, boundaries = true, candidates = true, tracks = true, spots = true,
       epipolar = true, no_go = true;
};

struct UiNotice {
  std::string text;
  double wall_time_s = 0;
};

struct UiState {
  Overlays overlays;
  ClickMode mode = ClickMode::surface;
  ViewTransform view;

  // Drawing a no-go zone (image pixels), between mouse press and release.
  bool drawing_zone = false;
  Vec2 zone_start_img, zone_end_img;
  // Hover readout.
  bool hovering_image = false;
  Vec2 hover_img;

  // Operator's pending device values; seeded once from the first snapshot.
  bool edits_seeded = false;
  float ptz_pan_deg = 0, ptz_tilt_deg = 0;
  int ptz_zoom = 0;
  float ptu_pan_deg = 0, ptu_tilt_deg = 0;
  int focus_step = 0;
  float volume = 1.0f;
  std::array<char, 256> record_stem{"recordings/take"};
  std::array<char, 256> calibration_path{"calibration.yaml"};  // OpenCV YAML
  bool log_autoscroll = true;
  bool show_help = false;  // the shortcut list (H)

  // UI-side errors (screenshot or file writes, script problems), shown in the status bar.
  std::vector<UiNotice> notices;
  void notify(std::string text, double wall_time_s);

  // Spectrogram bookkeeping: which engine tick's spectrum column was added last.
  std::uint64_t last_spectrum_tick = 0;

  FrameStats stats;
};

}  // namespace ldv::ui
