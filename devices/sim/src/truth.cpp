// Ground truth accessors for tests and benchmarks.
#include "ldv/sim/truth.h"

#include <algorithm>

namespace ldv::sim {

Truth::Truth(std::shared_ptr<const World> world) : world_(std::move(world)) {}

BeamHit Truth::beam(double ptu_pan_rad, double ptu_tilt_rad, double time_s) const {
  return world_->trace_beam(ptu_pan_rad, ptu_tilt_rad, time_s);
}

double Truth::distance_m(double ptu_pan_rad, double ptu_tilt_rad, double time_s) const {
  return beam(ptu_pan_rad, ptu_tilt_rad, time_s).distance_m;
}

SpotTruth Truth::spot(const CameraView& view, double ptu_pan_rad, double ptu_tilt_rad) const {
  SpotTruth s;
  s.hit = beam(ptu_pan_rad, ptu_tilt_rad, view.time_s);
  if (!s.hit.hit) return s;
  s.point_in_ldv = to_ldv(s.hit.point_world);
  const auto px = world_->project(view, s.hit.point_world);
  if (!px) return s;
  s.pixel = *px;
  s.in_image = geom::in_image(world_->intrinsics_at_zoom(view.zoom_position), *px);
  const Eigen::Vector3d cam = world_->world_from_camera(view.pan_rad, view.tilt_rad).translation;
  s.visible = s.in_image && world_->line_of_sight(cam, s.hit.point_world, view.time_s, 2e-3);
  return s;
}

SpotTruth Truth::spot_now(const CameraView& view) const {
  const BeamState b = world_->beam_state_at(view.time_s);
  return spot(view, b.ptu.pan_rad, b.ptu.tilt_rad);
}

Eigen::Vector3d Truth::to_ldv(const Eigen::Vector3d& point_world) const {
  return world_->world_from_ldv().inverse() * point_world;
}

Eigen::Vector3d Truth::to_world(const Eigen::Vector3d& point_in_ldv) const {
  return world_->world_from_ldv() * point_in_ldv;
}

cv::Mat Truth::surface_id_map(const CameraView& view) const {
  Renderer r(world_);
  return r.surface_id_map(view, true);
}

std::vector<PersonBox> Truth::person_boxes(const CameraView& view) const {
  const cv::Mat ids = surface_id_map(view);
  std::vector<PersonBox> out;
  for (const auto& p : world_->scene().people) {
    PersonBox b;
    b.person_id = p.id;
    const int want = kPersonIdBase + p.id;
    int x0 = ids.cols, y0 = ids.rows, x1 = -1, y1 = -1;
    for (int y = 0; y < ids.rows; ++y) {
      const int* row = ids.ptr<int>(y);
      for (int x = 0; x < ids.cols; ++x) {
        if (row[x] != want) continue;
        ++b.pixels;
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
    }
    if (b.pixels > 0) b.box = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
    out.push_back(b);
  }
  return out;
}

std::vector<std::optional<Eigen::Vector2d>> Truth::board_corner_pixels(
    const CameraView& view) const {
  std::vector<std::optional<Eigen::Vector2d>> out;
  for (const auto& c : world_->board_corners_world()) out.push_back(world_->project(view, c));
  return out;
}

}  // namespace ldv::sim
