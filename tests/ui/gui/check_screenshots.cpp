// Checks the GUI test's screenshots against the snapshots they were drawn from (the JSON sidecars
// save_screenshot writes): the camera feed is in the live view, each enabled overlay is drawn where
// the engine put it (and a disabled one is not), the detected spot's marker sits on the engine's
// spot, and the frame texture was created once. Prints every number it compares.
// Usage: ui_screenshot_check DIR
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "ldv/ui/overlay_style.h"
#include "ldv/ui/view_transform.h"

namespace {

using ldv::ui::Vec2;
using ldv::ui::ViewTransform;
namespace style = ldv::ui::style;

int failures = 0;

void expect(bool ok, const std::string& shot, const std::string& what) {
  std::printf("  [%s] %s: %s\n", ok ? "ok" : "FAIL", shot.c_str(), what.c_str());
  if (!ok) ++failures;
}

bool near_colour(const cv::Vec3b& bgr, style::Rgb c, int tol = 70) {
  return std::abs(bgr[2] - c.r) <= tol && std::abs(bgr[1] - c.g) <= tol &&
         std::abs(bgr[0] - c.b) <= tol;
}

cv::Vec3b at(const cv::Mat& img, Vec2 p) {
  const int x = static_cast<int>(std::lround(p.x)), y = static_cast<int>(std::lround(p.y));
  if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) return {0, 0, 0};
  return img.at<cv::Vec3b>(y, x);
}

// Fraction of points on a circle whose colour is close to `c` (best over radius +- 1 px, since
// anti-aliased rings are a few pixels wide).
double ring_fraction(const cv::Mat& img, Vec2 centre, double radius, style::Rgb c) {
  constexpr int kPoints = 48;
  int hits = 0;
  for (int i = 0; i < kPoints; ++i) {
    const double a = 2 * M_PI * i / kPoints;
    bool hit = false;
    for (double r = radius - 1; r <= radius + 1; r += 1)
      hit =
          hit || near_colour(at(img, {centre.x + r * std::cos(a), centre.y + r * std::sin(a)}), c);
    hits += hit;
  }
  return static_cast<double>(hits) / kPoints;
}

// Fraction of points along a rectangle's border with colour `c`.
double rect_fraction(const cv::Mat& img, Vec2 a, Vec2 b, style::Rgb c) {
  int hits = 0, total = 0;
  auto probe = [&](Vec2 p) {
    ++total;
    bool hit = false;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy) hit = hit || near_colour(at(img, {p.x + dx, p.y + dy}), c);
    hits += hit;
  };
  for (int i = 0; i <= 20; ++i) {
    const double t = i / 20.0;
    probe({a.x + t * (b.x - a.x), a.y});
    probe({a.x + t * (b.x - a.x), b.y});
    probe({a.x, a.y + t * (b.y - a.y)});
    probe({b.x, a.y + t * (b.y - a.y)});
  }
  return total ? static_cast<double>(hits) / total : 0.0;
}

Vec2 px(const nlohmann::json& j) {
  return {j[0].get<double>(), j[1].get<double>()};
}

std::string fmt(const char* f, double a, double b = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

struct Coverage {
  bool spot = false, candidates_on = false, candidates_off = false, no_go = false, zoom = false,
       wizard = false, tracks = false, measured = false;
};

void check_shot(const std::filesystem::path& json_path, Coverage& cov) {
  const std::string shot = json_path.stem().string();
  std::ifstream in(json_path);
  const nlohmann::json m = nlohmann::json::parse(in);
  const std::string dir = json_path.parent_path().string();
  const cv::Mat screen = cv::imread(dir + "/" + m["screenshot"].get<std::string>());
  expect(!screen.empty(), shot, "screenshot PNG readable");
  if (screen.empty()) return;
  expect(!m["snapshot"].is_null() && m.contains("frame"), shot,
         "drawn from a snapshot with a frame");
  if (m["snapshot"].is_null() || !m.contains("frame")) return;
  const cv::Mat frame = cv::imread(dir + "/" + m["frame"].get<std::string>());
  const auto& v = m["view"];
  ViewTransform view;
  view.set_canvas(px(v["canvas_origin"]), px(v["canvas_size"]));
  view.set_image(v["image_size"][0].get<int>(), v["image_size"][1].get<int>());
  view.set_zoom(v["zoom"].get<double>(), px(v["center"]));
  const auto& s = m["snapshot"];
  const auto& ov = m["overlays"];

  // Texture created once, updated in place.
  expect(m["frame_texture"]["creations"].get<int>() == 1, shot,
         "frame texture created " + std::to_string(m["frame_texture"]["creations"].get<int>()) +
             " time(s), uploaded " + std::to_string(m["frame_texture"]["uploads"].get<int>()));

  // The feed: grey levels in the view against the frame at the mapped image points, away from
  // markers. Correlation tolerates the regions' translucent tint; markers are skipped.
  std::vector<Vec2> markers;
  for (const auto& c : s["candidates"]) markers.push_back(view.to_screen(px(c["aim"])));
  if (!s["detected_spot"].is_null()) markers.push_back(view.to_screen(px(s["detected_spot"])));
  if (!s["predicted_spot"].is_null()) markers.push_back(view.to_screen(px(s["predicted_spot"])));
  std::vector<double> ga, gb;  // grey: screen, frame
  const Vec2 o = view.canvas_origin(), sz = view.canvas_size();
  for (int gy = 1; gy < 30; ++gy)
    for (int gx = 1; gx < 40; ++gx) {
      const Vec2 p{o.x + sz.x * gx / 40.0, o.y + sz.y * gy / 30.0};
      if (!view.shows(p)) continue;
      bool near_marker = false;
      for (const auto& mk : markers)
        near_marker = near_marker || std::hypot(p.x - mk.x, p.y - mk.y) < 40 ||
                      (p.x > mk.x && p.x < mk.x + 170 && std::abs(p.y - mk.y) < 14);  // label
      if (near_marker) continue;
      const cv::Vec3b sc = at(screen, p);
      const Vec2 q = view.to_image(p);
      const cv::Vec3b fr = frame.at<cv::Vec3b>(static_cast<int>(q.y), static_cast<int>(q.x));
      ga.push_back((sc[0] + sc[1] + sc[2]) / 3.0);
      gb.push_back((fr[0] + fr[1] + fr[2]) / 3.0);
    }
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < ga.size(); ++i) ma += ga[i], mb += gb[i];
  ma /= std::max<std::size_t>(1, ga.size());
  mb /= std::max<std::size_t>(1, gb.size());
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < ga.size(); ++i) {
    sab += (ga[i] - ma) * (gb[i] - mb);
    saa += (ga[i] - ma) * (ga[i] - ma);
    sbb += (gb[i] - mb) * (gb[i] - mb);
  }
  const double corr = sab / std::sqrt(std::max(1e-9, saa * sbb));
  expect(ga.size() > 200 && corr > 0.85, shot,
         fmt("feed: screen vs frame grey correlation %.3f over %.0f samples (need > 0.85, > 200)",
             corr, static_cast<double>(ga.size())));

  // Detected spot: the green ring at the engine's spot, and not beside it.
  if (ov["spots"].get<bool>() && !s["detected_spot"].is_null()) {
    const Vec2 p = view.to_screen(px(s["detected_spot"]));
    const double on = ring_fraction(screen, p, style::kSpotRingRadius, style::kDetectedSpot);
    const double off =
        ring_fraction(screen, {p.x + 45, p.y + 30}, style::kSpotRingRadius, style::kDetectedSpot);
    expect(on >= 0.6 && off <= 0.2, shot,
           fmt("detected spot ring at the engine's spot: %.2f of ring points green (need >= 0.6); "
               "45 px away: %.2f (need <= 0.2)",
               on, off));
    cov.spot = true;
  }
  // Candidates: rings at every aim point when on, none when off.
  for (const auto& c : s["candidates"]) {
    const Vec2 p = view.to_screen(px(c["aim"]));
    if (!view.shows(p)) continue;
    const style::Rgb colour = c["chosen"].get<bool>() ? style::kChosenCandidate : style::kCandidate;
    const double f = ring_fraction(screen, p, style::kCandidateRadius, colour);
    const std::string label = c["label"].get<std::string>();
    if (ov["candidates"].get<bool>()) {
      expect(f >= 0.5, shot,
             "candidate " + label + fmt(" ring: %.2f of points in its colour (need >= 0.5)", f));
      cov.candidates_on = true;
    } else {
      expect(f <= 0.15, shot,
             "candidate " + label +
                 fmt(" hidden: %.2f of ring points in its colour (need <= 0.15)", f));
      cov.candidates_off = true;
    }
  }
  if (ov["tracks"].get<bool>())
    for (const auto& t : s["tracks"]) {
      const Vec2 a = view.to_screen(px(t["top_left"])), b = view.to_screen(px(t["bottom_right"]));
      if (!view.shows(a) || !view.shows({b.x - 1, b.y - 1})) continue;  // zoomed out of view
      const double f = rect_fraction(screen, a, b, style::kTrack);
      expect(f >= 0.6, shot, fmt("person box: %.2f of its border magenta (need >= 0.6)", f));
      cov.tracks = true;
    }
  if (ov["no_go"].get<bool>())
    for (const auto& z : s["no_go_zones"]) {
      const Vec2 a = view.to_screen({z[0].get<double>(), z[1].get<double>()});
      const Vec2 b = view.to_screen({z[2].get<double>(), z[3].get<double>()});
      if (!view.shows(a) || !view.shows({b.x - 1, b.y - 1})) continue;  // zoomed out of view
      const double f = rect_fraction(screen, a, b, style::kNoGo);
      expect(f >= 0.6, shot, fmt("no-go zone: %.2f of its border red (need >= 0.6)", f));
      cov.no_go = true;
    }
  if (view.zoom() > 1.5) cov.zoom = true;
  if (s["wizard"]["active"].get<bool>() && s["wizard"]["picks"].get<int>() > 0) cov.wizard = true;
  if (!s["distance_m"].is_null() && s["focus_samples"].get<int>() > 0) cov.measured = true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: ui_screenshot_check DIR\n");
    return 2;
  }
  namespace fs = std::filesystem;
  std::vector<fs::path> sidecars;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(argv[1], ec))
    if (e.path().extension() == ".json") sidecars.push_back(e.path());
  std::sort(sidecars.begin(), sidecars.end());
  if (sidecars.empty()) {
    std::fprintf(stderr, "ui_screenshot_check: no screenshots in %s\n", argv[1]);
    return 1;
  }
  Coverage cov;
  for (const auto& p : sidecars) {
    std::printf("%s\n", p.filename().string().c_str());
    try {
      check_shot(p, cov);
    } catch (const std::exception& e) {
      expect(false, p.stem().string(), std::string("sidecar unreadable: ") + e.what());
    }
  }
  // The script must have exercised each overlay and action at least once.
  expect(cov.spot, "all", "some screenshot checked the detected spot");
  expect(cov.candidates_on && cov.candidates_off, "all", "candidates checked shown and hidden");
  expect(cov.no_go, "all", "some screenshot checked a no-go zone");
  expect(cov.tracks, "all", "some screenshot checked a person box");
  expect(cov.zoom, "all", "some screenshot was zoomed in (zoom > 1.5)");
  expect(cov.wizard, "all", "some screenshot shows the wizard with picked points");
  expect(cov.measured, "all", "some screenshot shows a measured distance and focus curve");
  std::printf("%d failure(s) over %zu screenshot(s)\n", failures, sidecars.size());
  return failures == 0 ? 0 : 1;
}
