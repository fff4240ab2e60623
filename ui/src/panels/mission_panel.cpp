// Mission panel: the surface candidates in the layout of the paper's Table 4 (label, distance,
// focus step, level; "-" where nothing was measured), the chosen surface and the event log.
#include <cstdio>

#include "panels/panel_context.h"

namespace ldv::ui {
namespace {

void candidate_table(const PanelContext& c) {
  const auto& cands = c.snap.candidates;
  const ImGuiTableFlags flags = ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg |
                                ImGuiTableFlags_ScrollY | ImGuiTableFlags_SizingStretchProp;
  const float height = ImGui::GetTextLineHeightWithSpacing() * 7.5f;
  if (!ImGui::BeginTable("candidates", 6, flags, ImVec2(0, height))) return;
  ImGui::TableSetupScrollFreeze(0, 1);
  ImGui::TableSetupColumn("Label");
  ImGui::TableSetupColumn("Dist (m)");
  ImGui::TableSetupColumn("+- (m)");
  ImGui::TableSetupColumn("Step");
  ImGui::TableSetupColumn("Level");
  ImGui::TableSetupColumn("Score");
  ImGui::TableHeadersRow();
  for (const auto& cand : cands) {
    ImGui::TableNextRow();
    if (cand.chosen) ImGui::TableSetBgColor(ImGuiTableBgTarget_RowBg0, IM_COL32(120, 80, 0, 160));
    ImGui::TableNextColumn();
    ImGui::Text("%s%s", cand.label.c_str(), cand.chosen ? " *" : "");
    ImGui::TableNextColumn();
    if (cand.distance_m)
      ImGui::Text("%.2f", *cand.distance_m);
    else
      ImGui::TextUnformatted("-");
    ImGui::TableNextColumn();
    if (cand.distance_error_m)
      ImGui::Text("%.2f", *cand.distance_error_m);
    else
      ImGui::TextUnformatted("-");
    ImGui::TableNextColumn();
    if (cand.focus_step)
      ImGui::Text("%d", *cand.focus_step);
    else
      ImGui::TextUnformatted("-");
    ImGui::TableNextColumn();
    if (cand.level)
      ImGui::Text("%d", *cand.level);
    else
      ImGui::TextUnformatted("-");
    ImGui::TableNextColumn();
    ImGui::Text("%.2f", cand.score);
  }
  ImGui::EndTable();
}

ImVec4 log_colour(const std::string& level) {
  if (level == "error") return ImVec4(1.0f, 0.35f, 0.3f, 1);
  if (level == "warn" || level == "warning") return ImVec4(1.0f, 0.8f, 0.3f, 1);
  if (level == "debug") return ImVec4(0.6f, 0.6f, 0.6f, 1);
  return ImVec4(0.85f, 0.85f, 0.85f, 1);
}

}  // namespace

void draw_mission_panel(PanelContext& c) {
  place_window({0, 500, 400, 276});
  if (!ImGui::Begin("Mission")) {
    ImGui::End();
    return;
  }
  const auto& s = c.snap;
  bool automatic = s.automatic;
  if (ImGui::Checkbox("Automatic [A]", &automatic)) c.push(control::SetAutomatic{automatic});
  ImGui::SameLine();
  ImGui::Text("phase: %s", s.mission_phase.empty() ? "-" : s.mission_phase.c_str());
  ImGui::SameLine();
  if (ImGui::SmallButton("Clear no-go")) c.push(control::ClearNoGoZones{});
  candidate_table(c);
  const control::Candidate* chosen = nullptr;
  for (const auto& cand : s.candidates)
    if (cand.chosen) chosen = &cand;
  if (chosen)
    ImGui::Text("Chosen: %s  %s  step %s  level %s", chosen->label.c_str(),
                format_distance(chosen->distance_m, chosen->distance_error_m).c_str(),
                chosen->focus_step ? std::to_string(*chosen->focus_step).c_str() : "-",
                chosen->level ? std::to_string(*chosen->level).c_str() : "-");
  else
    ImGui::TextDisabled("Chosen: none yet");

  ImGui::Checkbox("follow log", &c.ui.log_autoscroll);
  ImGui::BeginChild("log", ImVec2(0, 0), true);
  for (const auto& line : s.log)
    ImGui::TextColored(log_colour(line.level), "%8.2f %-5s %s", line.device_time_s,
                       line.level.c_str(), line.text.c_str());
  for (const auto& n : c.ui.notices)
    ImGui::TextColored(ImVec4(1.0f, 0.5f, 0.3f, 1), "   ui    %s", n.text.c_str());
  if (c.ui.log_autoscroll) ImGui::SetScrollHereY(1.0f);
  ImGui::EndChild();
  ImGui::End();
}

}  // namespace ldv::ui
