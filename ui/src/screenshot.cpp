#include "ldv/ui/screenshot.h"

#include <GL/gl.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "ldv/ui/workstation.h"

#ifndef GL_BGR
#define GL_BGR 0x80E0
#endif

namespace ldv::ui {
namespace {

nlohmann::json pixel(const control::Pixel& p) {
  return {p.x_px, p.y_px};
}

nlohmann::json describe(const Workstation& ws) {
  const UiState& ui = ws.state();
  const ViewTransform& v = ui.view;
  nlohmann::json j;
  j["view"] = {{"canvas_origin", {v.canvas_origin().x, v.canvas_origin().y}},
               {"canvas_size", {v.canvas_size().x, v.canvas_size().y}},
               {"image_size", {v.image_width(), v.image_height()}},
               {"zoom", v.zoom()},
               {"center", {v.center().x, v.center().y}}};
  const auto& o = ui.overlays;
  j["overlays"] = {
      {"regions", o.regions}, {"boundaries", o.boundaries}, {"candidates", o.candidates},
      {"tracks", o.tracks},   {"spots", o.spots},           {"epipolar", o.epipolar},
      {"no_go", o.no_go}};
  j["click_mode"] = to_string(ui.mode);
  j["frame_texture"] = {{"creations", ws.frame_texture().creations()},
                        {"uploads", ws.frame_texture().uploads()}};
  const auto& snap = ws.drawn_snapshot();
  if (!snap) {
    j["snapshot"] = nullptr;
    return j;
  }
  const control::Snapshot& s = *snap;
  nlohmann::json js;
  js["tick"] = s.tick;
  js["frame_sequence"] = s.frame_sequence;
  js["mission_phase"] = s.mission_phase;
  js["detected_spot"] = s.detected_spot ? pixel(*s.detected_spot) : nlohmann::json();
  js["predicted_spot"] = s.predicted_spot ? pixel(*s.predicted_spot) : nlohmann::json();
  js["candidates"] = nlohmann::json::array();
  for (const auto& c : s.candidates)
    js["candidates"].push_back({{"label", c.label},
                                {"aim", pixel(c.aim)},
                                {"chosen", c.chosen},
                                {"measured", c.measured}});
  js["tracks"] = nlohmann::json::array();
  for (const auto& t : s.tracks)
    js["tracks"].push_back(
        {{"id", t.id}, {"top_left", pixel(t.top_left)}, {"bottom_right", pixel(t.bottom_right)}});
  js["no_go_zones"] = nlohmann::json::array();
  for (const auto& z : s.no_go_zones)
    js["no_go_zones"].push_back({z.x0_px, z.y0_px, z.x1_px, z.y1_px});
  js["focus_samples"] = s.focus_curve.size();
  js["wizard"] = {{"active", s.wizard.active},           {"step", s.wizard.step},
                  {"picks", s.wizard.residuals.size()},  {"progress", s.wizard.progress},
                  {"instruction", s.wizard.instruction}, {"last_error", s.wizard.last_error}};
  js["distance_m"] = s.distance_m ? nlohmann::json(*s.distance_m) : nlohmann::json();
  j["snapshot"] = js;
  return j;
}

}  // namespace

bool save_screenshot(const std::string& dir, const std::string& name, int framebuffer_w,
                     int framebuffer_h, const Workstation& ws, std::string* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    if (error) *error = "cannot create screenshot folder '" + dir + "': " + ec.message();
    return false;
  }
  if (framebuffer_w <= 0 || framebuffer_h <= 0) {
    if (error) *error = "screenshot: empty framebuffer";
    return false;
  }
  cv::Mat shot(framebuffer_h, framebuffer_w, CV_8UC3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, framebuffer_w, framebuffer_h, GL_BGR, GL_UNSIGNED_BYTE, shot.data);
  cv::flip(shot, shot, 0);  // GL's origin is bottom-left
  const std::string base = (fs::path(dir) / name).string();
  try {
    if (!cv::imwrite(base + ".png", shot)) {
      if (error) *error = "cannot write '" + base + ".png'";
      return false;
    }
    nlohmann::json meta = describe(ws);
    meta["screenshot"] = name + ".png";
    meta["framebuffer_size"] = {framebuffer_w, framebuffer_h};
    const auto& snap = ws.drawn_snapshot();
    if (snap && !snap->frame_bgr.empty()) {
      cv::imwrite(base + "_frame.png", snap->frame_bgr);
      meta["frame"] = name + "_frame.png";
    }
    std::ofstream out(base + ".json");
    out << meta.dump(2) << "\n";
    if (!out) {
      if (error) *error = "cannot write '" + base + ".json'";
      return false;
    }
  } catch (const std::exception& e) {  // OpenCV reports encoder problems by exception
    if (error) *error = "screenshot '" + base + "': " + e.what();
    return false;
  }
  return true;
}

}  // namespace ldv::ui
