#pragma once
// The whole operator UI for one frame: the live view and its overlays, the device, audio, mission
// and calibration panels, the status bar and the keyboard shortcuts. Call draw() between
// ImGui::NewFrame() and ImGui::Render() on the UI thread. It reads only the snapshot it is given
// and changes the engine only through link.push().
#include <memory>

#include "ldv/control/snapshot.h"
#include "ldv/ui/actions.h"
#include "ldv/ui/engine_link.h"
#include "ldv/ui/gl_texture.h"
#include "ldv/ui/ui_state.h"

namespace ldv::ui {

struct WorkstationLayout {
  float width = 1280, height = 800;  // window size the default layout is made for
};

class Workstation {
 public:
  explicit Workstation(WorkstationLayout layout = {});

  // `snap` may be null (engine not started or failed): the panels then say so.
  void draw(const control::SnapshotPtr& snap, EngineLink& link, double wall_time_s);
  // For the script player and menus: same as pressing the shortcut.
  void perform(Action action, EngineLink& link);

  UiState& state() { return ui_; }
  const UiState& state() const { return ui_; }
  // The snapshot and the view mapping of the last draw() (what is on screen).
  const control::SnapshotPtr& drawn_snapshot() const { return drawn_; }
  const FrameTexture& frame_texture() const { return frame_texture_; }

 private:
  void handle_shortcuts(const control::Snapshot& snap, EngineLink& link);
  void update_textures(const control::Snapshot& snap, double wall_time_s);

  WorkstationLayout layout_;
  UiState ui_;
  FrameTexture frame_texture_;
  SpectrogramTexture spectrogram_;
  control::SnapshotPtr drawn_;
  std::uint64_t uploaded_frame_sequence_ = 0;
  bool uploaded_any_ = false;
  std::shared_ptr<const control::Snapshot> empty_;
};

}  // namespace ldv::ui
