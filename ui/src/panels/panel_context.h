#pragma once
// What every panel gets for one frame: the snapshot to draw from, the UI state, and the link to
// push commands to. Panels are free functions, one per file, with no state of their own.
#include <imgui.h>

#include <string>

#include "ldv/control/snapshot.h"
#include "ldv/ui/engine_link.h"
#include "ldv/ui/gl_texture.h"
#include "ldv/ui/overlay_style.h"
#include "ldv/ui/ui_state.h"

namespace ldv::ui {

struct PanelContext {
  const control::Snapshot& snap;
  bool have_engine;  // false: `snap` is an empty placeholder (engine not running)
  UiState& ui;
  EngineLink& link;
  const FrameTexture& frame;
  const SpectrogramTexture& spectrogram;
  double wall_time_s;
  void push(control::Command command) const { link.push(std::move(command)); }
};

// Default window placement for a 1280x800 screen (used only without a saved imgui.ini).
struct PanelRect {
  float x, y, w, h;
};
void place_window(const PanelRect& r);

PanelRect live_view_rect();
void draw_live_view(PanelContext& c);
void draw_device_panel(PanelContext& c);
void draw_audio_panel(PanelContext& c);
void draw_mission_panel(PanelContext& c);
void draw_calibration_panel(PanelContext& c);
void draw_status_bar(PanelContext& c, float screen_w, float screen_h);
void draw_help_window(PanelContext& c);

// Shared small helpers (panels/widgets.cpp).
ImU32 to_u32(style::Rgb c, int alpha = 255);
bool status_ok(const std::string& status);
void status_text(const char* label, const std::string& status);
std::string format_distance(const std::optional<double>& d, const std::optional<double>& err);
constexpr double kRadToDeg = 57.29577951308232;

}  // namespace ldv::ui
