#include "ldv/ui/workstation.h"

#include <imgui.h>

#include "panels/panel_context.h"

namespace ldv::ui {

Workstation::Workstation(WorkstationLayout layout)
    : layout_(layout), empty_(std::make_shared<const control::Snapshot>()) {}

void Workstation::update_textures(const control::Snapshot& snap, double wall_time_s) {
  // Upload only when the engine published a new camera frame; the texture is created once.
  if (!snap.frame_bgr.empty() &&
      (!uploaded_any_ || snap.frame_sequence != uploaded_frame_sequence_)) {
    std::string error;
    if (frame_texture_.upload(snap.frame_bgr, &error)) {
      uploaded_frame_sequence_ = snap.frame_sequence;
      uploaded_any_ = true;
    } else if (!error.empty() && (ui_.notices.empty() || ui_.notices.back().text != error)) {
      ui_.notify(error, wall_time_s);
    }
  }
  if (!snap.audio.spectrum_db.empty() && snap.tick != ui_.last_spectrum_tick) {
    spectrogram_.add_column(snap.audio.spectrum_db, -100.0f, -10.0f);
    ui_.last_spectrum_tick = snap.tick;
  }
}

void Workstation::handle_shortcuts(const control::Snapshot& snap, EngineLink& link) {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput || io.KeyCtrl || io.KeyAlt || io.KeySuper) return;
  for (const auto& a : action_table())
    if (a.key != 0 && ImGui::IsKeyPressed(a.key, false))
      ldv::ui::perform(a.action, snap, ui_, link);
}

void Workstation::perform(Action action, EngineLink& link) {
  ldv::ui::perform(action, drawn_ ? *drawn_ : *empty_, ui_, link);
}

void Workstation::draw(const control::SnapshotPtr& snap, EngineLink& link, double wall_time_s) {
  drawn_ = snap;
  const control::Snapshot& s = snap ? *snap : *empty_;
  if (snap) {
    ui_.stats.saw_snapshot(snap->tick, wall_time_s);
    update_textures(s, wall_time_s);
  }
  PanelContext c{s, snap != nullptr, ui_, link, frame_texture_, spectrogram_, wall_time_s};
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  draw_live_view(c);
  draw_device_panel(c);
  draw_audio_panel(c);
  draw_mission_panel(c);
  draw_calibration_panel(c);
  draw_help_window(c);
  draw_status_bar(c, display.x > 0 ? display.x : layout_.width,
                  display.y > 0 ? display.y : layout_.height);
  handle_shortcuts(s, link);
}

}  // namespace ldv::ui
