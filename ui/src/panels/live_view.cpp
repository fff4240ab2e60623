// The live PTZ view: the camera frame (a texture updated in place), the overlays drawn from the
// snapshot, the view's own zoom and pan, and clicks turned into commands in camera-image pixels.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "panels/panel_context.h"

namespace ldv::ui {
namespace {

ImVec2 iv(Vec2 v) {
  return ImVec2(static_cast<float>(v.x), static_cast<float>(v.y));
}
Vec2 vv(ImVec2 v) {
  return {v.x, v.y};
}
Vec2 vv(const control::Pixel& p) {
  return {p.x_px, p.y_px};
}

ImU32 region_colour(int id, int alpha) {
  // Golden-ratio hues so that neighbouring ids differ.
  const float h = std::fmod(0.618034f * static_cast<float>(id), 1.0f);
  float r, g, b;
  ImGui::ColorConvertHSVtoRGB(h, 0.6f, 0.95f, r, g, b);
  return IM_COL32(static_cast<int>(r * 255), static_cast<int>(g * 255), static_cast<int>(b * 255),
                  alpha);
}

void label(ImDrawList* dl, ImVec2 at, ImU32 colour, const char* text) {
  const ImVec2 size = ImGui::CalcTextSize(text);
  dl->AddRectFilled(ImVec2(at.x - 2, at.y - 1), ImVec2(at.x + size.x + 2, at.y + size.y + 1),
                    IM_COL32(0, 0, 0, 170), 3.0f);
  dl->AddText(at, colour, text);
}

void draw_toolbar(PanelContext& c) {
  auto& o = c.ui.overlays;
  ImGui::TextUnformatted("Overlays:");
  ImGui::SameLine();
  ImGui::Checkbox("Regions", &o.regions);
  ImGui::SameLine();
  ImGui::Checkbox("Bounds", &o.boundaries);
  ImGui::SameLine();
  ImGui::Checkbox("Candidates", &o.candidates);
  ImGui::SameLine();
  ImGui::Checkbox("Tracks", &o.tracks);
  ImGui::SameLine();
  ImGui::Checkbox("Spots", &o.spots);
  ImGui::SameLine();
  ImGui::Checkbox("Epipolar", &o.epipolar);
  ImGui::SameLine();
  ImGui::Checkbox("No-go", &o.no_go);

  ImGui::TextUnformatted("Click:");
  ImGui::SameLine();
  int mode = static_cast<int>(c.ui.mode);
  ImGui::RadioButton("Surface [1]", &mode, static_cast<int>(ClickMode::surface));
  ImGui::SameLine();
  ImGui::RadioButton("Seed [2]", &mode, static_cast<int>(ClickMode::seed));
  ImGui::SameLine();
  ImGui::RadioButton("No-go [3]", &mode, static_cast<int>(ClickMode::no_go));
  ImGui::SameLine();
  ImGui::RadioButton("Calib [4]", &mode, static_cast<int>(ClickMode::wizard_pick));
  c.ui.mode = static_cast<ClickMode>(mode);
  ImGui::SameLine();
  bool automatic = c.snap.automatic;
  if (ImGui::Checkbox("Auto [A]", &automatic)) c.push(control::SetAutomatic{automatic});
  ImGui::SameLine();
  ImGui::Text("x%.1f", c.ui.view.zoom());
  ImGui::SameLine();
  if (ImGui::SmallButton("Fit")) c.ui.view.reset();
}

void draw_overlays(const PanelContext& c, ImDrawList* dl) {
  const auto& s = c.snap;
  const auto& o = c.ui.overlays;
  const ViewTransform& v = c.ui.view;
  if (o.regions || o.boundaries) {
    for (const auto& r : s.regions) {
      if (r.outline.size() < 3) continue;
      std::vector<ImVec2> pts;
      pts.reserve(r.outline.size());
      for (const auto& p : r.outline) pts.push_back(iv(v.to_screen(vv(p))));
      if (o.regions) {
        // A fan from the centroid: fine for the star-shaped regions segmentation produces, and
        // unlike AddConvexPolyFilled it does not smear concave outlines.
        const ImVec2 centre = iv(v.to_screen(vv(r.centroid)));
        const ImU32 fill = region_colour(r.id, 50);
        for (std::size_t i = 0; i < pts.size(); ++i)
          dl->AddTriangleFilled(centre, pts[i], pts[(i + 1) % pts.size()], fill);
      }
      if (o.boundaries)
        dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), to_u32(style::kRegionBoundary),
                        ImDrawFlags_Closed, 1.5f);
    }
  }
  if (o.no_go) {
    for (const auto& z : s.no_go_zones) {
      const ImVec2 a = iv(v.to_screen({std::min(z.x0_px, z.x1_px), std::min(z.y0_px, z.y1_px)}));
      const ImVec2 b = iv(v.to_screen({std::max(z.x0_px, z.x1_px), std::max(z.y0_px, z.y1_px)}));
      dl->AddRectFilled(a, b, to_u32(style::kNoGo, 45));
      dl->AddRect(a, b, to_u32(style::kNoGo), 0.0f, 0, style::kNoGoThickness);
      label(dl, ImVec2(a.x + 4, a.y + 4), to_u32(style::kNoGo), "NO-GO");
    }
  }
  if (c.ui.drawing_zone) {
    const ImVec2 a = iv(v.to_screen(c.ui.zone_start_img));
    const ImVec2 b = iv(v.to_screen(c.ui.zone_end_img));
    dl->AddRect(ImVec2(std::min(a.x, b.x), std::min(a.y, b.y)),
                ImVec2(std::max(a.x, b.x), std::max(a.y, b.y)), to_u32(style::kZoneDraft, 200),
                0.0f, 0, 1.5f);
  }
  if (o.tracks) {
    for (const auto& t : s.tracks) {
      const ImVec2 a = iv(v.to_screen(vv(t.top_left)));
      const ImVec2 b = iv(v.to_screen(vv(t.bottom_right)));
      dl->AddRect(a, b, to_u32(style::kTrack), 0.0f, 0, style::kTrackThickness);
      char text[32];
      std::snprintf(text, sizeof text, "person %d", t.id);
      label(dl, ImVec2(a.x, a.y - 16), to_u32(style::kTrack), text);
    }
  }
  if (o.epipolar && s.epipolar_segment.size() >= 2) {
    std::vector<ImVec2> pts;
    for (const auto& p : s.epipolar_segment) pts.push_back(iv(v.to_screen(vv(p))));
    dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), to_u32(style::kEpipolar, 220), 0,
                    2.0f);
    dl->AddCircleFilled(pts.front(), 3.0f, to_u32(style::kEpipolar));
    dl->AddCircleFilled(pts.back(), 3.0f, to_u32(style::kEpipolar));
  }
  if (o.candidates) {
    for (const auto& cand : s.candidates) {
      const ImVec2 p = iv(v.to_screen(vv(cand.aim)));
      const auto colour = cand.chosen ? style::kChosenCandidate : style::kCandidate;
      dl->AddCircle(p, style::kCandidateRadius, to_u32(colour), 24, style::kCandidateThickness);
      if (cand.chosen) dl->AddCircle(p, style::kCandidateRadius + 5, to_u32(colour), 24, 2.0f);
      char text[96];
      if (cand.measured)
        std::snprintf(text, sizeof text, "%s %s lvl %d", cand.label.c_str(),
                      format_distance(cand.distance_m, std::nullopt).c_str(),
                      cand.level.value_or(0));
      else
        std::snprintf(text, sizeof text, "%s (%.2f)", cand.label.c_str(), cand.score);
      label(dl, ImVec2(p.x + style::kPredictedRingRadius + 8, p.y - 7), to_u32(colour), text);
    }
  }
  if (o.spots) {
    if (s.predicted_spot) {
      const ImVec2 p = iv(v.to_screen(vv(*s.predicted_spot)));
      const ImU32 col = to_u32(style::kPredictedSpot);
      // Outside the detected ring and the candidate ring, so all three stay visible together.
      const float r = style::kPredictedRingRadius;
      dl->AddCircle(p, r, col, 28, 2.0f);
      dl->AddLine(ImVec2(p.x - r - 6, p.y), ImVec2(p.x - r + 2, p.y), col, 2.0f);
      dl->AddLine(ImVec2(p.x + r - 2, p.y), ImVec2(p.x + r + 6, p.y), col, 2.0f);
      dl->AddLine(ImVec2(p.x, p.y - r - 6), ImVec2(p.x, p.y - r + 2), col, 2.0f);
      dl->AddLine(ImVec2(p.x, p.y + r - 2), ImVec2(p.x, p.y + r + 6), col, 2.0f);
    }
    if (s.detected_spot) {
      const ImVec2 p = iv(v.to_screen(vv(*s.detected_spot)));
      const ImU32 col = to_u32(style::kDetectedSpot);
      dl->AddCircle(p, style::kSpotRingRadius, col, 32, style::kSpotRingThickness);
      dl->AddLine(ImVec2(p.x - 4, p.y), ImVec2(p.x + 4, p.y), col, 1.0f);
      dl->AddLine(ImVec2(p.x, p.y - 4), ImVec2(p.x, p.y + 4), col, 1.0f);
    }
  }
}

// Mouse on the canvas: wheel zooms about the cursor, right/middle drag pans, left click acts in
// the current mode. Everything ends in UI state or one pushed command.
void handle_mouse(PanelContext& c, bool hovered) {
  ImGuiIO& io = ImGui::GetIO();
  ViewTransform& v = c.ui.view;
  const Vec2 mouse = vv(io.MousePos);
  c.ui.hovering_image = hovered && v.shows(mouse);
  if (c.ui.hovering_image) c.ui.hover_img = v.to_image(mouse);
  if (hovered && io.MouseWheel != 0.0f) v.zoom_about(mouse, std::pow(1.2, io.MouseWheel));
  if (ImGui::IsItemActive() && (ImGui::IsMouseDragging(ImGuiMouseButton_Right, 0.0f) ||
                                ImGui::IsMouseDragging(ImGuiMouseButton_Middle, 0.0f)))
    v.pan_by({io.MouseDelta.x, io.MouseDelta.y});

  const int w = v.image_width(), h = v.image_height();
  auto clamp_img = [&](Vec2 p) {
    return Vec2{std::clamp(p.x, 0.0, w - 1.0), std::clamp(p.y, 0.0, h - 1.0)};
  };
  if (c.ui.mode == ClickMode::no_go) {
    if (ImGui::IsItemClicked(ImGuiMouseButton_Left) && v.shows(mouse)) {
      c.ui.drawing_zone = true;
      c.ui.zone_start_img = c.ui.zone_end_img = clamp_img(v.to_image(mouse));
    }
    if (c.ui.drawing_zone && ImGui::IsMouseDown(ImGuiMouseButton_Left))
      c.ui.zone_end_img = clamp_img(v.to_image(mouse));
    if (c.ui.drawing_zone && ImGui::IsMouseReleased(ImGuiMouseButton_Left)) {
      c.ui.drawing_zone = false;
      const Vec2 a = c.ui.zone_start_img, b = c.ui.zone_end_img;
      const control::PixelRect rect{std::min(a.x, b.x), std::min(a.y, b.y), std::max(a.x, b.x),
                                    std::max(a.y, b.y)};
      if (rect.x1_px - rect.x0_px >= 2 && rect.y1_px - rect.y0_px >= 2)
        c.push(control::AddNoGoZone{rect});
    }
    return;
  }
  c.ui.drawing_zone = false;
  if (!ImGui::IsItemClicked(ImGuiMouseButton_Left) || !v.shows(mouse)) return;
  const Vec2 p = v.to_image(mouse);
  switch (c.ui.mode) {
    case ClickMode::surface: c.push(control::PickSurface{p.x, p.y}); break;
    case ClickMode::seed: c.push(control::SeedLaserSpot{p.x, p.y}); break;
    case ClickMode::wizard_pick: c.push(control::WizardPick{p.x, p.y}); break;
    case ClickMode::no_go: break;
  }
}

}  // namespace

PanelRect live_view_rect() {
  return {0, 0, 760, 500};
}

void draw_live_view(PanelContext& c) {
  place_window(live_view_rect());
  if (!ImGui::Begin("Live view", nullptr,
                    ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse)) {
    ImGui::End();
    return;
  }
  draw_toolbar(c);

  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImVec2 avail = ImGui::GetContentRegionAvail();
  avail.y -= ImGui::GetTextLineHeightWithSpacing();  // room for the readout line
  avail.x = std::max(avail.x, 32.0f);
  avail.y = std::max(avail.y, 32.0f);
  ViewTransform& v = c.ui.view;
  v.set_canvas(vv(origin), vv(avail));
  if (c.frame.valid())
    v.set_image(c.frame.width(), c.frame.height());
  else if (!c.snap.frame_bgr.empty())
    v.set_image(c.snap.frame_bgr.cols, c.snap.frame_bgr.rows);

  ImGui::InvisibleButton("canvas", avail,
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                             ImGuiButtonFlags_MouseButtonMiddle);
  const bool hovered = ImGui::IsItemHovered();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 end(origin.x + avail.x, origin.y + avail.y);
  dl->AddRectFilled(origin, end, IM_COL32(20, 20, 24, 255));
  dl->PushClipRect(origin, end, true);
  if (c.frame.valid()) {
    dl->AddImage(c.frame.imgui_id(), iv(v.to_screen({0, 0})),
                 iv(v.to_screen({static_cast<double>(c.frame.width()),
                                 static_cast<double>(c.frame.height())})));
    draw_overlays(c, dl);
  } else {
    // Without an engine, say why (the first notice is the engine's start error).
    std::string msg = c.have_engine ? "waiting for the first camera frame..."
                                    : "engine not running: see the status bar and the event log";
    if (!c.have_engine && !c.ui.notices.empty()) msg += "\n\n" + c.ui.notices.front().text;
    dl->AddText(ImGui::GetFont(), ImGui::GetFontSize(), ImVec2(origin.x + 20, origin.y + 20),
                IM_COL32(230, 200, 80, 255), msg.c_str(), nullptr, avail.x - 40);
  }
  dl->PopClipRect();
  handle_mouse(c, hovered);

  if (c.ui.hovering_image)
    ImGui::Text("image (%.0f, %.0f) px   mode: %s   wheel: zoom, right-drag: pan", c.ui.hover_img.x,
                c.ui.hover_img.y, to_string(c.ui.mode));
  else
    ImGui::Text("mode: %s   phase: %s", to_string(c.ui.mode), c.snap.mission_phase.c_str());
  ImGui::End();
}

}  // namespace ldv::ui
