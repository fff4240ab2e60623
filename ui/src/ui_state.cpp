#include "ldv/ui/ui_state.h"

namespace ldv::ui {

const char* to_string(ClickMode mode) {
  switch (mode) {
    case ClickMode::surface: return "pick surface";
    case ClickMode::seed: return "laser seed";
    case ClickMode::no_go: return "draw no-go zone";
    case ClickMode::wizard_pick: return "calibration pick";
  }
  return "?";
}

void UiState::notify(std::string text, double wall_time_s) {
  // Keep the last few: the status bar shows the newest, the log window all of them.
  constexpr std::size_t kKeep = 50;
  if (notices.size() >= kKeep) notices.erase(notices.begin());
  notices.push_back({std::move(text), wall_time_s});
}

}  // namespace ldv::ui
