// Device panel: PTZ, PTU (with limits), and the vibrometer - focus step, signal level, laser,
// velocity range, the device's autofocus and ours, the focus curve (level against step, as in the
// paper's Fig. 5) and the measured distance with its error bar.
#include <algorithm>
#include <array>
#include <cstdio>

#include "panels/panel_context.h"

namespace ldv::ui {
namespace {

constexpr std::array kVelocityRanges{1.0, 2.0, 10.0, 50.0};  // mm/s/V, NOTES.md section 5

void seed_edits(PanelContext& c) {
  if (c.ui.edits_seeded || !c.have_engine) return;
  const auto& d = c.snap.devices;
  c.ui.ptz_pan_deg = static_cast<float>(d.ptz_pan_rad * kRadToDeg);
  c.ui.ptz_tilt_deg = static_cast<float>(d.ptz_tilt_rad * kRadToDeg);
  c.ui.ptz_zoom = d.ptz_zoom_position;
  c.ui.ptu_pan_deg = static_cast<float>(d.ptu_pan_rad * kRadToDeg);
  c.ui.ptu_tilt_deg = static_cast<float>(d.ptu_tilt_rad * kRadToDeg);
  c.ui.focus_step = d.focus_step;
  c.ui.volume = static_cast<float>(c.snap.audio.volume);
  c.ui.edits_seeded = true;
}

void draw_ptz(PanelContext& c) {
  const auto& d = c.snap.devices;
  ImGui::Text("now: pan %.2f deg  tilt %.2f deg  zoom %d", d.ptz_pan_rad * kRadToDeg,
              d.ptz_tilt_rad * kRadToDeg, d.ptz_zoom_position);
  ImGui::SetNextItemWidth(110);
  ImGui::DragFloat("pan##ptz", &c.ui.ptz_pan_deg, 0.1f, -170.0f, 170.0f, "%.2f deg");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(110);
  ImGui::DragFloat("tilt##ptz", &c.ui.ptz_tilt_deg, 0.1f, -90.0f, 90.0f, "%.2f deg");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(90);
  ImGui::DragInt("zoom##ptz", &c.ui.ptz_zoom, 16.0f, 0, 16384);
  ImGui::SameLine();
  if (ImGui::Button("Move##ptz"))
    c.push(control::MovePtz{c.ui.ptz_pan_deg / kRadToDeg, c.ui.ptz_tilt_deg / kRadToDeg,
                            c.ui.ptz_zoom});
}

// A horizontal gauge of `value` within [lo, hi].
void limit_gauge(const char* id, double value, double lo, double hi) {
  const float frac =
      hi > lo ? static_cast<float>(std::clamp((value - lo) / (hi - lo), 0.0, 1.0)) : 0;
  char text[64];
  std::snprintf(text, sizeof text, "%.1f in [%.1f, %.1f] deg", value * kRadToDeg, lo * kRadToDeg,
                hi * kRadToDeg);
  ImGui::PushID(id);
  ImGui::ProgressBar(frac, ImVec2(-1, 0), text);
  ImGui::PopID();
}

void draw_ptu(PanelContext& c) {
  const auto& d = c.snap.devices;
  limit_gauge("pan", d.ptu_pan_rad, d.ptu_pan_min_rad, d.ptu_pan_max_rad);
  limit_gauge("tilt", d.ptu_tilt_rad, d.ptu_tilt_min_rad, d.ptu_tilt_max_rad);
  const float pan_lo = static_cast<float>(d.ptu_pan_min_rad * kRadToDeg);
  const float pan_hi = static_cast<float>(d.ptu_pan_max_rad * kRadToDeg);
  const float tilt_lo = static_cast<float>(d.ptu_tilt_min_rad * kRadToDeg);
  const float tilt_hi = static_cast<float>(d.ptu_tilt_max_rad * kRadToDeg);
  ImGui::SetNextItemWidth(150);
  ImGui::SliderFloat("pan##ptu", &c.ui.ptu_pan_deg, pan_lo, std::max(pan_lo, pan_hi), "%.2f deg");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(150);
  ImGui::SliderFloat("tilt##ptu", &c.ui.ptu_tilt_deg, tilt_lo, std::max(tilt_lo, tilt_hi),
                     "%.2f deg");
  ImGui::SameLine();
  if (ImGui::Button("Move##ptu"))
    c.push(control::MovePtu{c.ui.ptu_pan_deg / kRadToDeg, c.ui.ptu_tilt_deg / kRadToDeg});
}

// Level against focus step (Fig. 5): every sample the engine measured, the best one marked, the
// current step as a vertical line.
void focus_curve_plot(const PanelContext& c, ImVec2 size) {
  const auto& curve = c.snap.focus_curve;
  const auto& d = c.snap.devices;
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  ImGui::Dummy(size);
  const ImVec2 p1(p0.x + size.x, p0.y + size.y);
  dl->AddRectFilled(p0, p1, IM_COL32(25, 25, 30, 255));
  const float left = 36, bottom = 16, top = 6, right = 8;
  const ImVec2 a(p0.x + left, p0.y + top), b(p1.x - right, p1.y - bottom);
  dl->AddRect(a, b, IM_COL32(110, 110, 120, 255));
  if (curve.empty()) {
    dl->AddText(ImVec2(a.x + 8, a.y + 8), IM_COL32(160, 160, 160, 255),
                "focus curve: no samples yet (run a focus)");
    return;
  }
  int s_lo = curve.front().step, s_hi = s_lo, l_hi = 1;
  const control::FocusSample* best = &curve.front();
  for (const auto& f : curve) {
    s_lo = std::min(s_lo, f.step);
    s_hi = std::max(s_hi, f.step);
    l_hi = std::max(l_hi, f.level);
    if (f.level > best->level) best = &f;
  }
  if (s_hi - s_lo < 10) {
    s_lo -= 5;
    s_hi += 5;
  }
  const float l_top = static_cast<float>(l_hi) * 1.15f;
  auto map = [&](double step, double level) {
    return ImVec2(a.x + static_cast<float>((step - s_lo) / (s_hi - s_lo)) * (b.x - a.x),
                  b.y - static_cast<float>(level / l_top) * (b.y - a.y));
  };
  char text[32];
  std::snprintf(text, sizeof text, "%d", s_lo);
  dl->AddText(ImVec2(a.x, b.y + 1), IM_COL32(170, 170, 170, 255), text);
  std::snprintf(text, sizeof text, "%d", s_hi);
  dl->AddText(ImVec2(b.x - ImGui::CalcTextSize(text).x, b.y + 1), IM_COL32(170, 170, 170, 255),
              text);
  dl->AddText(ImVec2(0.5f * (a.x + b.x) - 30, b.y + 1), IM_COL32(170, 170, 170, 255), "focus step");
  std::snprintf(text, sizeof text, "%d", static_cast<int>(l_top));
  dl->AddText(ImVec2(p0.x + 2, a.y), IM_COL32(170, 170, 170, 255), text);
  dl->AddText(ImVec2(p0.x + 2, b.y - 14), IM_COL32(170, 170, 170, 255), "0");
  dl->AddText(ImVec2(p0.x + 2, 0.5f * (a.y + b.y) - 7), IM_COL32(170, 170, 170, 255), "lvl");
  dl->PushClipRect(a, b, true);
  // Samples in step order so coarse and fine passes join into one curve.
  std::vector<control::FocusSample> sorted = curve;
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& x, const auto& y) { return x.step < y.step; });
  for (std::size_t i = 1; i < sorted.size(); ++i)
    dl->AddLine(map(sorted[i - 1].step, sorted[i - 1].level), map(sorted[i].step, sorted[i].level),
                IM_COL32(90, 170, 255, 200), 1.5f);
  for (const auto& f : curve)
    dl->AddCircleFilled(map(f.step, f.level), 2.5f, IM_COL32(150, 210, 255, 255));
  const ImVec2 bp = map(best->step, best->level);
  dl->AddCircle(bp, 6, IM_COL32(255, 230, 0, 255), 16, 2.0f);
  const float cx = map(d.focus_step, 0).x;
  dl->AddLine(ImVec2(cx, a.y), ImVec2(cx, b.y), IM_COL32(255, 120, 80, 200), 1.0f);
  dl->PopClipRect();
  std::snprintf(text, sizeof text, "best %d @ %d", best->level, best->step);
  dl->AddText(ImVec2(b.x - ImGui::CalcTextSize(text).x - 4, a.y + 2), IM_COL32(255, 230, 0, 255),
              text);
}

// The measured distance as a point with an error bar on a short scale around it.
void distance_bar(const PanelContext& c) {
  const auto& s = c.snap;
  ImGui::Text("Distance: %s", format_distance(s.distance_m, s.distance_error_m).c_str());
  if (!s.distance_m) return;
  const double d = *s.distance_m, e = s.distance_error_m.value_or(0.0);
  const double half_span = std::max(0.5, 3.0 * e);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const ImVec2 size(ImGui::GetContentRegionAvail().x, 22);
  ImGui::Dummy(size);
  auto x_of = [&](double m) {
    return p0.x + 10 + static_cast<float>((m - (d - half_span)) / (2 * half_span)) * (size.x - 20);
  };
  const float y = p0.y + 11;
  dl->AddLine(ImVec2(p0.x + 10, y), ImVec2(p0.x + size.x - 10, y), IM_COL32(120, 120, 130, 255));
  dl->AddLine(ImVec2(x_of(d - e), y), ImVec2(x_of(d + e), y), IM_COL32(255, 200, 60, 255), 3.0f);
  dl->AddLine(ImVec2(x_of(d - e), y - 6), ImVec2(x_of(d - e), y + 6), IM_COL32(255, 200, 60, 255),
              2);
  dl->AddLine(ImVec2(x_of(d + e), y - 6), ImVec2(x_of(d + e), y + 6), IM_COL32(255, 200, 60, 255),
              2);
  dl->AddCircleFilled(ImVec2(x_of(d), y), 4, IM_COL32(255, 255, 255, 255));
}

void draw_ldv(PanelContext& c) {
  const auto& d = c.snap.devices;
  char text[64];
  std::snprintf(text, sizeof text, "level %d / %d", d.signal_level, d.signal_full_scale);
  const float frac =
      d.signal_full_scale > 0
          ? std::clamp(static_cast<float>(d.signal_level) / d.signal_full_scale, 0.f, 1.f)
          : 0.f;
  ImGui::PushStyleColor(ImGuiCol_PlotHistogram, ImVec4(0.2f, 0.8f, 0.3f, 1));
  ImGui::ProgressBar(frac, ImVec2(-1, 0), text);
  ImGui::PopStyleColor();

  bool laser = d.laser_on;
  if (ImGui::Checkbox("Laser [L]", &laser)) c.push(control::SetLaser{laser});
  ImGui::SameLine();
  ImGui::SetNextItemWidth(120);
  char range[32];
  std::snprintf(range, sizeof range, "%g mm/s/V", d.velocity_range_mm_s_per_v);
  if (ImGui::BeginCombo("range", range)) {
    for (double r : kVelocityRanges) {
      std::snprintf(range, sizeof range, "%g mm/s/V", r);
      if (ImGui::Selectable(range, r == d.velocity_range_mm_s_per_v))
        c.push(control::SetVelocityRange{r});
    }
    ImGui::EndCombo();
  }
  ImGui::SameLine();
  ImGui::Text("step %d", d.focus_step);

  ImGui::SetNextItemWidth(220);
  ImGui::SliderInt("##focus_step", &c.ui.focus_step, d.focus_min_step,
                   std::max(d.focus_min_step, d.focus_max_step), "focus step %d");
  ImGui::SameLine();
  if (ImGui::Button("Set step")) c.push(control::SetFocusStep{c.ui.focus_step});

  if (ImGui::Button("Fast focus [F]")) c.push(control::Focus{control::FocusStrategy::fast});
  ImGui::SameLine();
  if (ImGui::Button("Paper focus [G]")) c.push(control::Focus{control::FocusStrategy::paper});
  ImGui::SameLine();
  if (ImGui::Button("Device autofocus [B]"))
    c.push(control::Focus{control::FocusStrategy::builtin});
  ImGui::SameLine();
  if (ImGui::Button("Cancel [Esc]")) c.push(control::CancelCurrent{});
  if (d.autofocus_running || d.autofocus_progress > 0.0) {
    std::snprintf(text, sizeof text, "autofocus %s %.0f%%",
                  d.autofocus_running ? "running" : "done", 100.0 * d.autofocus_progress);
    ImGui::ProgressBar(static_cast<float>(d.autofocus_progress), ImVec2(-1, 0), text);
  }
  focus_curve_plot(c, ImVec2(ImGui::GetContentRegionAvail().x, 130));
  distance_bar(c);
}

}  // namespace

void draw_device_panel(PanelContext& c) {
  place_window({760, 0, 520, 500});
  if (!ImGui::Begin("Devices")) {
    ImGui::End();
    return;
  }
  seed_edits(c);
  const auto& d = c.snap.devices;
  if (ImGui::CollapsingHeader("PTZ camera", ImGuiTreeNodeFlags_DefaultOpen)) {
    status_text("camera", d.camera_status);
    draw_ptz(c);
  }
  if (ImGui::CollapsingHeader("Pan-tilt unit", ImGuiTreeNodeFlags_DefaultOpen)) {
    status_text("PTU", d.ptu_status);
    draw_ptu(c);
  }
  if (ImGui::CollapsingHeader("Vibrometer", ImGuiTreeNodeFlags_DefaultOpen)) {
    status_text("LDV", d.ldv_status);
    draw_ldv(c);
  }
  ImGui::End();
}

}  // namespace ldv::ui
