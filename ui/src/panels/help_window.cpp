// Help window (H): every keyboard shortcut from the action table, the mouse bindings of the live
// view, and where the window layout is kept. The list is the table the shortcuts run from, so it
// cannot drift from what the keys do.
#include "ldv/ui/actions.h"
#include "panels/panel_context.h"

namespace ldv::ui {

void draw_help_window(PanelContext& c) {
  if (!c.ui.show_help) return;
  ImGui::SetNextWindowPos(ImVec2(300, 60), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(520, 600), ImGuiCond_FirstUseEver);
  if (!ImGui::Begin("Help: shortcuts", &c.ui.show_help)) {
    ImGui::End();
    return;
  }
  ImGui::TextWrapped(
      "Keys act when no text field has the keyboard and no Ctrl/Alt/Super is held. Every key is "
      "also a --script action name.");
  const ImGuiTableFlags flags =
      ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingStretchProp;
  if (ImGui::BeginTable("shortcuts", 3, flags)) {
    ImGui::TableSetupColumn("Key");
    ImGui::TableSetupColumn("Action");
    ImGui::TableSetupColumn("Script name");
    ImGui::TableHeadersRow();
    for (const auto& a : action_table()) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(a.key != 0 ? a.key_label : "-");
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(a.help);
      ImGui::TableNextColumn();
      ImGui::TextDisabled("%s", a.name);
    }
    ImGui::EndTable();
  }
  ImGui::Separator();
  ImGui::TextUnformatted("Live view mouse:");
  ImGui::BulletText("left click: act in the click mode (surface, seed, calibration point)");
  ImGui::BulletText("left drag in mode 3: draw a no-go zone");
  ImGui::BulletText("wheel: zoom about the cursor; right or middle drag: pan; Home: fit");
  ImGui::Separator();
  const char* ini = ImGui::GetIO().IniFilename;
  ImGui::TextWrapped("Window layout: %s",
                     ini ? ini : "not saved in this run (a script plays, or --ini none)");
  ImGui::End();
}

}  // namespace ldv::ui
