#pragma once
// Scripted operator input for the GUI test and the UI benchmark (--script FILE). One step a line:
//   <frame> <verb> [args]     '#' starts a comment
// Verbs: click X Y | drag X0 Y0 X1 Y1 | wheel X Y STEPS   (camera-image pixels; the player turns
//        them into mouse events at the live view's current zoom and pan, so the UI's own click
//        handling runs)
//        drag_screen X0 Y0 X1 Y1 (window pixels: drag a window's title bar, a splitter, ...)
//        click_candidate LABEL (click where the latest snapshot says candidate LABEL is)
//        key NAME (a shortcut key: F, A, 1, ESC, F1, ...) | action NAME (actions.h)
//        screenshot NAME | quit
#include <optional>
#include <string>
#include <vector>

#include "ldv/control/snapshot.h"
#include "ldv/ui/view_transform.h"

struct ImGuiIO;

namespace ldv::ui {

struct ScriptStep {
  int frame = 0;
  std::string verb;
  std::vector<std::string> args;
  int line = 0;
};

// Parses a whole script; on error returns nullopt and sets `error` to "LINE: what".
std::optional<std::vector<ScriptStep>> parse_script(const std::string& text, std::string* error);
std::optional<std::vector<ScriptStep>> load_script(const std::string& path, std::string* error);

class ScriptPlayer {
 public:
  explicit ScriptPlayer(std::vector<ScriptStep> steps) : steps_(std::move(steps)) {}

  // Call between the platform backend's NewFrame and ImGui::NewFrame: schedules this frame's input
  // steps and overrides mouse and keys (the real pointer is ignored while a script plays).
  // Problems (unknown candidate, ...) are appended to `errors`.
  void inject_input(int frame, ImGuiIO& io, const ViewTransform& view,
                    const control::Snapshot* snap, std::vector<std::string>& errors);
  // The non-input steps due at `frame` (action, screenshot, quit), in file order.
  std::vector<ScriptStep> commands_due(int frame) const;
  int last_frame() const;

 private:
  struct MouseEvent {
    int frame;
    Vec2 screen;
    bool down;
    float wheel;
  };
  struct KeyEvent {
    int frame;
    int key;
    bool down;
  };
  std::vector<ScriptStep> steps_;
  std::vector<MouseEvent> mouse_;
  std::vector<KeyEvent> keys_;
  Vec2 mouse_pos_{-1e6, -1e6};
  bool mouse_down_ = false;
};

}  // namespace ldv::ui
