// Audio panel: waveform, scrolling spectrogram, level meter, playback controls, recording and the
// live quality estimate - all from the snapshot's AudioView.
#include <algorithm>
#include <cstdio>

#include "panels/panel_context.h"

namespace ldv::ui {

void draw_audio_panel(PanelContext& c) {
  place_window({760, 500, 520, 276});
  if (!ImGui::Begin("Audio")) {
    ImGui::End();
    return;
  }
  const auto& a = c.snap.audio;
  status_text("audio", c.snap.devices.audio_status);
  ImGui::SameLine();
  ImGui::Text("  SNR %.1f dB", a.snr_db);

  // Level meter: -60..0 dBFS.
  const float level = static_cast<float>(std::clamp((a.level_dbfs + 60.0) / 60.0, 0.0, 1.0));
  char text[64];
  std::snprintf(text, sizeof text, "%.1f dBFS", a.level_dbfs);
  ImGui::PushStyleColor(ImGuiCol_PlotHistogram, a.level_dbfs > -3 ? ImVec4(0.9f, 0.2f, 0.2f, 1)
                                                                  : ImVec4(0.2f, 0.75f, 0.3f, 1));
  ImGui::ProgressBar(level, ImVec2(-1, 0), text);
  ImGui::PopStyleColor();

  const float w = ImGui::GetContentRegionAvail().x;
  if (a.waveform.empty())
    ImGui::TextDisabled("waveform: no audio yet");
  else
    ImGui::PlotLines("##waveform", a.waveform.data(), static_cast<int>(a.waveform.size()), 0,
                     "waveform (enhanced)", -1.0f, 1.0f, ImVec2(w, 50));
  if (c.spectrogram.valid()) {
    ImGui::Image(c.spectrogram.imgui_id(), ImVec2(w, 64), ImVec2(c.spectrogram.u_left(), 0),
                 ImVec2(c.spectrogram.u_right(), 1));
    ImGui::SameLine(8);
    ImGui::Text("%.0f Hz", a.spectrum_max_hz);
  } else {
    ImGui::TextDisabled("spectrogram: no spectrum yet");
  }

  // Playback: checkbox and slider show the engine's state; changing them pushes SetPlayback.
  bool muted = a.muted;
  if (ImGui::Checkbox("Mute [M]", &muted)) c.push(control::SetPlayback{muted, c.ui.volume});
  ImGui::SameLine();
  ImGui::TextUnformatted(a.playing ? "playing" : "stopped");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(140);
  if (ImGui::SliderFloat("volume", &c.ui.volume, 0.0f, 2.0f, "%.2f"))
    c.push(control::SetPlayback{a.muted, c.ui.volume});
  ImGui::SameLine();
  ImGui::Text("quality");
  ImGui::SameLine();
  std::snprintf(text, sizeof text, "%.2f", a.quality_estimate);
  ImGui::ProgressBar(static_cast<float>(std::clamp(a.quality_estimate, 0.0, 1.0)), ImVec2(-1, 0),
                     text);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "Band audibility of 300-3400 Hz from the enhancer's noise estimate (SII-style,\n"
        "-15..+15 dB mapped to 0..1): an SNR indicator, not a measured STOI.");

  ImGui::SetNextItemWidth(220);
  ImGui::InputText("file stem", c.ui.record_stem.data(), c.ui.record_stem.size());
  ImGui::SameLine();
  if (a.recording) {
    if (ImGui::Button("Stop [R]")) c.push(control::StopRecording{});
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1, 0.3f, 0.3f, 1), "REC %s", a.recording_path.c_str());
  } else if (ImGui::Button("Record [R]")) {
    c.push(control::StartRecording{std::string(c.ui.record_stem.data())});
  }
  ImGui::End();
}

}  // namespace ldv::ui
