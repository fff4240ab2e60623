// The World: geometry, people, board and device state (skeleton; geometry lands next).
#include "ldv/sim/world.h"

#include <algorithm>
#include <cmath>

namespace ldv::sim {

struct World::Impl {};

namespace {

// Time to cover `distance` with a trapezoidal profile (speed v, acceleration a), and the
// distance covered after `t`.
double profile_duration(double distance, double v, double a) {
  distance = std::abs(distance);
  if (distance <= 0) return 0;
  if (v * v / a >= distance) return 2.0 * std::sqrt(distance / a);  // triangular
  return distance / v + v / a;
}

double profile_position(double distance, double v, double a, double t) {
  const double sign = distance < 0 ? -1.0 : 1.0;
  const double d = std::abs(distance);
  if (d <= 0 || t <= 0) return 0;
  const double total = profile_duration(d, v, a);
  if (t >= total) return distance;
  double s;
  if (v * v / a >= d) {  // triangular: peak speed sqrt(a d)
    const double th = total / 2;
    s = t <= th ? 0.5 * a * t * t : d - 0.5 * a * (total - t) * (total - t);
  } else {
    const double ta = v / a;
    if (t <= ta)
      s = 0.5 * a * t * t;
    else if (t <= total - ta)
      s = 0.5 * a * ta * ta + v * (t - ta);
    else
      s = d - 0.5 * a * (total - t) * (total - t);
  }
  return sign * s;
}

}  // namespace

geom::PanTilt PtuMotion::at(double time_s) const {
  const double t = time_s - start_time_s;
  return {
      from.pan_rad + profile_position(to.pan_rad - from.pan_rad, pan_speed_rad_s, accel_rad_s2, t),
      from.tilt_rad +
          profile_position(to.tilt_rad - from.tilt_rad, tilt_speed_rad_s, accel_rad_s2, t)};
}

double PtuMotion::arrival_time_s() const {
  return start_time_s +
         std::max(profile_duration(to.pan_rad - from.pan_rad, pan_speed_rad_s, accel_rad_s2),
                  profile_duration(to.tilt_rad - from.tilt_rad, tilt_speed_rad_s, accel_rad_s2));
}

World::World(Scene scene, std::uint64_t seed)
    : scene_(std::move(scene)), seed_(seed), rig_(scene_.rig_extrinsics()) {
  impl_ = std::make_shared<Impl>();
  if (scene_.board.present) board_pose_ = scene_.board.world_from_board;
}

std::optional<RayHit> World::cast_ray(const Eigen::Vector3d&, const Eigen::Vector3d&, double, bool,
                                      double, double) const {
  return std::nullopt;
}

BeamHit World::trace_beam(double, double, double) const {
  return {};
}

BeamHit World::trace_beam_at(double time_s) const {
  const BeamState s = beam_state_at(time_s);
  return trace_beam(s.ptu.pan_rad, s.ptu.tilt_rad, time_s);
}

std::vector<PersonState> World::people_at(double) const {
  return {};
}

bool World::line_of_sight(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double time_s,
                          double tolerance_m) const {
  const Eigen::Vector3d d = b - a;
  const double len = d.norm();
  if (len <= tolerance_m) return true;
  const auto hit = cast_ray(a, d / len, time_s, true, tolerance_m, len - tolerance_m);
  return !hit.has_value();
}

double World::focal_px_at_zoom(int zoom_position) const {
  const PtzParams& p = scene_.ptz;
  const double u = std::clamp(double(zoom_position) / p.zoom_max, 0.0, 1.0);
  return p.focal_wide_px *
         std::pow(p.focal_tele_px / p.focal_wide_px, std::pow(u, p.zoom_law_exponent));
}

geom::Intrinsics World::intrinsics_at_zoom(int zoom_position) const {
  const PtzParams& p = scene_.ptz;
  geom::Intrinsics k;
  const double f = focal_px_at_zoom(zoom_position);
  k.fx_px = f;
  k.fy_px = f * p.aspect_ratio;
  k.cx_px = 0.5 * (p.width_px - 1) + p.principal_offset_x_px;
  k.cy_px = 0.5 * (p.height_px - 1) + p.principal_offset_y_px;
  const double fade = p.focal_wide_px / f;
  k.k1 = p.k1_wide * fade;
  k.k2 = p.k2_wide * fade;
  k.width_px = p.width_px;
  k.height_px = p.height_px;
  return k;
}

geom::Rigid3 World::world_from_camera(double cam_pan_rad, double cam_tilt_rad) const {
  return scene_.rig.world_from_ldv * geom::ldv_from_camera(rig_, cam_pan_rad, cam_tilt_rad);
}

std::optional<Eigen::Vector2d> World::project(const CameraView& view,
                                              const Eigen::Vector3d& point_world) const {
  const geom::Rigid3 camera_from_world = world_from_camera(view.pan_rad, view.tilt_rad).inverse();
  return geom::project(intrinsics_at_zoom(view.zoom_position), camera_from_world * point_world);
}

void World::set_beam_state(double ptu_pan_rad, double ptu_tilt_rad, bool laser_on, int focus_step,
                           double time_s) {
  std::lock_guard lock(mutex_);
  ptu_motion_ = PtuMotion{};
  ptu_motion_.start_time_s = time_s;
  ptu_motion_.from = ptu_motion_.to = {ptu_pan_rad, ptu_tilt_rad};
  laser_on_ = laser_on;
  focus_step_ = focus_step;
}

void World::set_ptu_motion(const PtuMotion& motion) {
  std::lock_guard lock(mutex_);
  ptu_motion_ = motion;
}

PtuMotion World::ptu_motion() const {
  std::lock_guard lock(mutex_);
  return ptu_motion_;
}

void World::set_laser(bool on) {
  std::lock_guard lock(mutex_);
  laser_on_ = on;
}

void World::set_focus_step(int step) {
  std::lock_guard lock(mutex_);
  focus_step_ = step;
}

BeamState World::beam_state_at(double time_s) const {
  std::lock_guard lock(mutex_);
  BeamState s;
  s.ptu = ptu_motion_.at(time_s);
  s.ptu_moving = ptu_motion_.moving_at(time_s);
  s.laser_on = laser_on_;
  s.focus_step = focus_step_;
  return s;
}

void World::set_camera_view(const CameraView& view) {
  std::lock_guard lock(mutex_);
  camera_view_ = view;
}

CameraView World::camera_view() const {
  std::lock_guard lock(mutex_);
  return camera_view_;
}

void World::set_board_pose(const geom::Rigid3& world_from_board) {
  std::lock_guard lock(mutex_);
  board_pose_ = world_from_board;
  ++static_version_;
}

void World::remove_board() {
  std::lock_guard lock(mutex_);
  board_pose_.reset();
  ++static_version_;
}

std::optional<geom::Rigid3> World::board_pose() const {
  std::lock_guard lock(mutex_);
  return board_pose_;
}

std::vector<Eigen::Vector3d> World::board_corners_world() const {
  const auto pose = board_pose();
  std::vector<Eigen::Vector3d> out;
  if (!pose) return out;
  const BoardSpec& b = scene_.board;
  for (int j = 0; j < b.rows; ++j)
    for (int i = 0; i < b.cols; ++i)
      out.push_back(*pose * Eigen::Vector3d(i * b.square_m, j * b.square_m, 0));
  return out;
}

std::uint64_t World::static_version() const {
  std::lock_guard lock(mutex_);
  return static_version_;
}

}  // namespace ldv::sim
