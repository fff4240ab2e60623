#include "ldv/ui/actions.h"

#include <GLFW/glfw3.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <string>

namespace ldv::ui {
namespace {

using control::Command;

constexpr std::array kActions{
    ActionInfo{Action::mode_surface, "mode_surface", GLFW_KEY_1, "1", "Click mode: pick surface"},
    ActionInfo{Action::mode_seed, "mode_seed", GLFW_KEY_2, "2", "Click mode: laser seed point"},
    ActionInfo{Action::mode_no_go, "mode_no_go", GLFW_KEY_3, "3", "Click mode: draw no-go zone"},
    ActionInfo{Action::mode_wizard_pick, "mode_wizard_pick", GLFW_KEY_4, "4",
               "Click mode: calibration laser point"},
    ActionInfo{Action::toggle_automatic, "toggle_automatic", GLFW_KEY_A, "A",
               "Automatic mode on/off"},
    ActionInfo{Action::cancel, "cancel", GLFW_KEY_ESCAPE, "Esc", "Cancel the running action"},
    ActionInfo{Action::focus_fast, "focus_fast", GLFW_KEY_F, "F", "Our fast focus"},
    ActionInfo{Action::focus_paper, "focus_paper", GLFW_KEY_G, "G", "Paper's multi-scale focus"},
    ActionInfo{Action::focus_builtin, "focus_builtin", GLFW_KEY_B, "B", "Device autofocus"},
    ActionInfo{Action::toggle_laser, "toggle_laser", GLFW_KEY_L, "L", "Laser on/off"},
    ActionInfo{Action::toggle_mute, "toggle_mute", GLFW_KEY_M, "M", "Mute/unmute playback"},
    ActionInfo{Action::toggle_record, "toggle_record", GLFW_KEY_R, "R", "Start/stop recording"},
    ActionInfo{Action::clear_no_go, "clear_no_go", GLFW_KEY_DELETE, "Del", "Clear no-go zones"},
    ActionInfo{Action::overlay_regions, "overlay_regions", GLFW_KEY_F1, "F1",
               "Overlay: segmentation regions"},
    ActionInfo{Action::overlay_boundaries, "overlay_boundaries", GLFW_KEY_F2, "F2",
               "Overlay: region boundaries"},
    ActionInfo{Action::overlay_candidates, "overlay_candidates", GLFW_KEY_F3, "F3",
               "Overlay: ranked candidates"},
    ActionInfo{Action::overlay_tracks, "overlay_tracks", GLFW_KEY_F4, "F4",
               "Overlay: person boxes and tracks"},
    ActionInfo{Action::overlay_spots, "overlay_spots", GLFW_KEY_F5, "F5",
               "Overlay: detected and predicted spot"},
    ActionInfo{Action::overlay_epipolar, "overlay_epipolar", GLFW_KEY_F6, "F6",
               "Overlay: epipolar segment"},
    ActionInfo{Action::overlay_no_go, "overlay_no_go", GLFW_KEY_F7, "F7", "Overlay: no-go zones"},
    ActionInfo{Action::view_reset, "view_reset", GLFW_KEY_HOME, "Home", "View: fit whole image"},
    ActionInfo{Action::view_zoom_in, "view_zoom_in", GLFW_KEY_EQUAL, "+", "View: zoom in"},
    ActionInfo{Action::view_zoom_out, "view_zoom_out", GLFW_KEY_MINUS, "-", "View: zoom out"},
    ActionInfo{Action::wizard_start, "wizard_start", GLFW_KEY_W, "W", "Calibration: start"},
    ActionInfo{Action::wizard_next, "wizard_next", GLFW_KEY_N, "N", "Calibration: next step"},
    ActionInfo{Action::wizard_back, "wizard_back", 0, "", "Calibration: previous step"},
    ActionInfo{Action::wizard_accept, "wizard_accept", GLFW_KEY_ENTER, "Enter",
               "Calibration: accept step"},
    ActionInfo{Action::wizard_abort, "wizard_abort", 0, "", "Calibration: abort"},
    ActionInfo{Action::wizard_save, "wizard_save", 0, "", "Calibration: save to file"},
    ActionInfo{Action::wizard_load, "wizard_load", 0, "", "Calibration: load from file"},
    ActionInfo{Action::toggle_help, "toggle_help", GLFW_KEY_H, "H",
               "Help: this list of shortcuts on/off"},
};

control::Wizard wizard(control::WizardAction a, const UiState& ui) {
  return control::Wizard{a, a == control::WizardAction::save || a == control::WizardAction::load
                                ? std::string(ui.calibration_path.data())
                                : std::string()};
}

}  // namespace

std::span<const ActionInfo> action_table() {
  return kActions;
}

const ActionInfo& info(Action action) {
  for (const auto& a : kActions)
    if (a.action == action) return a;
  return kActions.front();
}

std::optional<Action> action_by_name(std::string_view name) {
  for (const auto& a : kActions)
    if (name == a.name) return a.action;
  return std::nullopt;
}

std::optional<int> key_by_name(std::string_view name) {
  std::string upper(name);
  std::transform(upper.begin(), upper.end(), upper.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  if (upper.size() == 1 && std::isalnum(static_cast<unsigned char>(upper[0])))
    return static_cast<int>(upper[0]);  // GLFW letter and digit codes are their ASCII values
  if (upper.size() >= 2 && upper[0] == 'F' && std::isdigit(static_cast<unsigned char>(upper[1]))) {
    const int n = std::stoi(upper.substr(1));
    if (n >= 1 && n <= 12) return GLFW_KEY_F1 + n - 1;
  }
  if (upper == "ESC" || upper == "ESCAPE") return GLFW_KEY_ESCAPE;
  if (upper == "HOME") return GLFW_KEY_HOME;
  if (upper == "DEL" || upper == "DELETE") return GLFW_KEY_DELETE;
  if (upper == "ENTER") return GLFW_KEY_ENTER;
  if (upper == "+" || upper == "=") return GLFW_KEY_EQUAL;
  if (upper == "-") return GLFW_KEY_MINUS;
  return std::nullopt;
}

void perform(Action action, const control::Snapshot& snap, UiState& ui, EngineLink& link) {
  using control::WizardAction;
  auto& o = ui.overlays;
  switch (action) {
    case Action::mode_surface: ui.mode = ClickMode::surface; return;
    case Action::mode_seed: ui.mode = ClickMode::seed; return;
    case Action::mode_no_go: ui.mode = ClickMode::no_go; return;
    case Action::mode_wizard_pick: ui.mode = ClickMode::wizard_pick; return;
    case Action::toggle_automatic: link.push(control::SetAutomatic{!snap.automatic}); return;
    case Action::cancel:
      ui.drawing_zone = false;
      link.push(control::CancelCurrent{});
      return;
    case Action::focus_fast: link.push(control::Focus{control::FocusStrategy::fast}); return;
    case Action::focus_paper: link.push(control::Focus{control::FocusStrategy::paper}); return;
    case Action::focus_builtin: link.push(control::Focus{control::FocusStrategy::builtin}); return;
    case Action::toggle_laser: link.push(control::SetLaser{!snap.devices.laser_on}); return;
    case Action::toggle_mute: link.push(control::SetPlayback{!snap.audio.muted, ui.volume}); return;
    case Action::toggle_record:
      if (snap.audio.recording)
        link.push(control::StopRecording{});
      else
        link.push(control::StartRecording{std::string(ui.record_stem.data())});
      return;
    case Action::clear_no_go: link.push(control::ClearNoGoZones{}); return;
    case Action::overlay_regions: o.regions = !o.regions; return;
    case Action::overlay_boundaries: o.boundaries = !o.boundaries; return;
    case Action::overlay_candidates: o.candidates = !o.candidates; return;
    case Action::overlay_tracks: o.tracks = !o.tracks; return;
    case Action::overlay_spots: o.spots = !o.spots; return;
    case Action::overlay_epipolar: o.epipolar = !o.epipolar; return;
    case Action::overlay_no_go: o.no_go = !o.no_go; return;
    case Action::view_reset: ui.view.reset(); return;
    case Action::view_zoom_in: {
      const Vec2 o2 = ui.view.canvas_origin(), s2 = ui.view.canvas_size();
      ui.view.zoom_about({o2.x + 0.5 * s2.x, o2.y + 0.5 * s2.y}, 1.25);
      return;
    }
    case Action::view_zoom_out: {
      const Vec2 o2 = ui.view.canvas_origin(), s2 = ui.view.canvas_size();
      ui.view.zoom_about({o2.x + 0.5 * s2.x, o2.y + 0.5 * s2.y}, 0.8);
      return;
    }
    case Action::wizard_start: link.push(wizard(WizardAction::start, ui)); return;
    case Action::wizard_next: link.push(wizard(WizardAction::next, ui)); return;
    case Action::wizard_back: link.push(wizard(WizardAction::back, ui)); return;
    case Action::wizard_accept: link.push(wizard(WizardAction::accept, ui)); return;
    case Action::wizard_abort: link.push(wizard(WizardAction::abort, ui)); return;
    case Action::wizard_save: link.push(wizard(WizardAction::save, ui)); return;
    case Action::wizard_load: link.push(wizard(WizardAction::load, ui)); return;
    case Action::toggle_help: ui.show_help = !ui.show_help; return;
  }
}

}  // namespace ldv::ui
