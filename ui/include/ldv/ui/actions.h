#pragma once
// Operator actions shared by keyboard shortcuts, menu/buttons and the --script player. Each one
// either flips UI state (overlay, mode, view) or pushes exactly one command.
#include <optional>
#include <span>
#include <string_view>

#include "ldv/control/snapshot.h"
#include "ldv/ui/engine_link.h"
#include "ldv/ui/ui_state.h"

namespace ldv::ui {

enum class Action {
  mode_surface,
  mode_seed,
  mode_no_go,
  mode_wizard_pick,
  toggle_automatic,
  cancel,
  focus_fast,
  focus_paper,
  focus_builtin,
  toggle_laser,
  toggle_mute,
  toggle_record,
  clear_no_go,
  overlay_regions,
  overlay_boundaries,
  overlay_candidates,
  overlay_tracks,
  overlay_spots,
  overlay_epipolar,
  overlay_no_go,
  view_reset,
  view_zoom_in,
  view_zoom_out,
  wizard_start,
  wizard_next,
  wizard_back,
  wizard_accept,
  wizard_abort,
  wizard_save,
  wizard_load,
  toggle_help,
};

struct ActionInfo {
  Action action;
  const char* name;  // for --script ("action focus_fast")
  int key;           // GLFW key code of the shortcut, 0 for none
  const char* key_label;
  const char* help;
};

std::span<const ActionInfo> action_table();
const ActionInfo& info(Action action);
std::optional<Action> action_by_name(std::string_view name);
std::optional<int> key_by_name(std::string_view name);  // "F", "1", "ESC", "F1", "HOME", ...

// Does the action: UI state changes here, engine changes as one pushed command.
void perform(Action action, const control::Snapshot& snap, UiState& ui, EngineLink& link);

}  // namespace ldv::ui
