// Small drawing helpers shared by the panels.
#include <cstdio>

#include "panels/panel_context.h"

namespace ldv::ui {

void place_window(const PanelRect& r) {
  ImGui::SetNextWindowPos(ImVec2(r.x, r.y), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(r.w, r.h), ImGuiCond_FirstUseEver);
}

ImU32 to_u32(style::Rgb c, int alpha) {
  return IM_COL32(c.r, c.g, c.b, alpha);
}

bool status_ok(const std::string& status) {
  return status.empty() || status == "ok";
}

void status_text(const char* label, const std::string& status) {
  const bool ok = status_ok(status);
  const ImVec4 colour = ok ? ImVec4(0.45f, 0.9f, 0.45f, 1) : ImVec4(1.0f, 0.35f, 0.3f, 1);
  ImGui::TextColored(colour, "%s: %s", label, status.empty() ? "-" : status.c_str());
}

std::string format_distance(const std::optional<double>& d, const std::optional<double>& err) {
  if (!d) return "-";
  char b[64];
  if (err)
    std::snprintf(b, sizeof b, "%.2f +- %.2f m", *d, *err);
  else
    std::snprintf(b, sizeof b, "%.2f m", *d);
  return b;
}

}  // namespace ldv::ui
