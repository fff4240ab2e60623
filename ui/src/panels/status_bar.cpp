// Status bar along the bottom: device states, engine tick rate, UI frame time, the newest error.
#include "panels/panel_context.h"

namespace ldv::ui {

void draw_status_bar(PanelContext& c, float screen_w, float screen_h) {
  const float h = ImGui::GetFrameHeight() + 6;
  ImGui::SetNextWindowPos(ImVec2(0, screen_h - h), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(screen_w, h), ImGuiCond_Always);
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                                 ImGuiWindowFlags_NoSavedSettings |
                                 ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav;
  ImGui::Begin("##status", nullptr, flags);
  const auto& s = c.snap;
  // Only the state word ("timeout", "disconnected", ...): the device panel has the whole text.
  auto brief = [](const std::string& st) { return st.substr(0, st.find(':')); };
  if (!c.have_engine) {
    ImGui::TextColored(ImVec4(1, 0.35f, 0.3f, 1), "engine: not running");
  } else {
    const auto& d = s.devices;
    status_text("cam", brief(d.camera_status));
    ImGui::SameLine();
    status_text("ptu", brief(d.ptu_status));
    ImGui::SameLine();
    status_text("ldv", brief(d.ldv_status));
    ImGui::SameLine();
    status_text("audio", brief(d.audio_status));
    ImGui::SameLine();
    ImGui::Text("| engine %.1f ticks/s  tick %llu  t=%.2f s", s.engine_ticks_per_s,
                static_cast<unsigned long long>(s.tick), s.device_time_s);
  }
  ImGui::SameLine();
  ImGui::Text("| UI %.1f ms (median %.1f)", c.ui.stats.last_ms(), c.ui.stats.median_ms());
  ImGui::SameLine();
  ImGui::Text("| %s%s | H: help", s.automatic ? "AUTO " : "",
              s.devices.laser_on ? "LASER ON" : "laser off");
  if (!c.ui.notices.empty()) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1, 0.5f, 0.3f, 1), "| %s", c.ui.notices.back().text.c_str());
  } else if (!s.log.empty() && s.log.back().level == "error") {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1, 0.35f, 0.3f, 1), "| %s", s.log.back().text.c_str());
  }
  ImGui::End();
}

}  // namespace ldv::ui
