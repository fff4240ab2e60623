// The World: ray casting against the scene, people walking their paths, the board, and the
// state the simulated devices set (PTU motion, laser, focus, camera view).
#include "ldv/sim/world.h"

#include <algorithm>
#include <cmath>

#include "world_internal.h"

namespace ldv::sim {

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

namespace {

PersonTimeline make_timeline(const PersonSpec& p) {
  PersonTimeline tl;
  tl.spec = &p;
  double t = 0;
  Eigen::Vector3d facing(0, 0, -1);  // towards the rig until the first step
  const std::size_t n = p.path.size();
  const std::size_t legs = p.loop ? n : n - 1;
  for (std::size_t i = 0; i < n; ++i) {
    const Waypoint& w = p.path[i];
    if (w.pause_s > 0) {
      tl.segments.push_back({t, t + w.pause_s, w.position_world, w.position_world, facing});
      t += w.pause_s;
    }
    if (i >= legs) break;
    const Waypoint& next = p.path[(i + 1) % n];
    const Eigen::Vector3d d = next.position_world - w.position_world;
    const double len = d.norm();
    if (len < 1e-9) continue;
    const Eigen::Vector3d horiz(d.x(), 0, d.z());
    if (horiz.norm() > 1e-9) facing = horiz.normalized();
    const double dt = len / w.speed_m_s;
    tl.segments.push_back({t, t + dt, w.position_world, next.position_world, facing});
    t += dt;
  }
  tl.cycle_s = p.loop && t > 0 ? t : 0.0;
  if (tl.cycle_s == 0) {
    // Stand at the end forever.
    const Eigen::Vector3d end = p.path.back().position_world;
    tl.segments.push_back({t, 1e300, end, end, facing});
  }
  // Standing before the first step: face the first walking direction.
  for (std::size_t i = 0; i < tl.segments.size(); ++i) {
    if ((tl.segments[i].to - tl.segments[i].from).norm() > 1e-9) {
      for (std::size_t k = 0; k < i; ++k) tl.segments[k].facing = tl.segments[i].facing;
      break;
    }
  }
  return tl;
}

}  // namespace

World::World(Scene scene, std::uint64_t seed)
    : scene_(std::move(scene)), seed_(seed), rig_(scene_.rig_extrinsics()) {
  auto impl = std::make_shared<Impl>();
  impl->geometry = detail::build_geometry(scene_);
  for (const auto& p : scene_.people) impl->people.push_back(make_timeline(p));
  impl->mirror_center_in_ptu =
      scene_.rig.mirror_normal_in_ptu.normalized() * scene_.rig.mirror_offset_in_ptu_m;
  impl_ = impl;
  if (scene_.board.present) board_pose_ = scene_.board.world_from_board;
}

std::optional<RayHit> World::cast_ray(const Eigen::Vector3d& origin_world,
                                      const Eigen::Vector3d& dir_world, double time_s,
                                      bool include_people, double t_min, double t_max) const {
  const auto board = board_pose();
  std::optional<detail::Quad> bq;
  if (board) bq = detail::board_quad(scene_.board, *board);
  std::vector<detail::PersonShape> shapes;
  if (include_people) shapes = detail::person_shapes(scene_, people_at(time_s));
  RayHit hit;
  if (!detail::cast(impl_->geometry, bq ? &*bq : nullptr, include_people ? &shapes : nullptr,
                    origin_world, dir_world, t_min, t_max, &hit))
    return std::nullopt;
  return hit;
}

BeamHit World::trace_beam(double ptu_pan_rad, double ptu_tilt_rad, double time_s) const {
  BeamHit out;
  const auto ray = geom::laser_ray(rig_, ptu_pan_rad, ptu_tilt_rad);
  if (!ray) return out;
  const geom::Rigid3& w = scene_.rig.world_from_ldv;
  out.mirror_point_world = w * ray->mirror_hit_in_ldv;
  out.direction_world = (w.rotation * ray->direction_in_ldv).normalized();
  // The mirror is a disc around the plane's point closest to the PTU's centre.
  const Eigen::Vector3d center_in_ldv =
      geom::ldv_from_ptu(rig_, ptu_pan_rad, ptu_tilt_rad) * impl_->mirror_center_in_ptu;
  if ((ray->mirror_hit_in_ldv - center_in_ldv).norm() > scene_.rig.mirror_radius_m) {
    out.missed_mirror = true;
    return out;
  }
  const auto hit = cast_ray(out.mirror_point_world, out.direction_world, time_s, true, 1e-4);
  if (!hit) return out;
  out.hit = true;
  out.point_world = hit->point_world;
  out.normal_world = hit->normal_world;
  out.distance_m = ray->lens_to_mirror_m + hit->t;
  out.incidence_cos = std::abs(hit->normal_world.dot(out.direction_world));
  if (hit->id >= kPersonIdBase) {
    out.person_id = hit->id - kPersonIdBase;
    out.surface_id = -1;
    out.optics = SurfaceOptics{false, 0.9};
  } else if (hit->id == kBoardId) {
    out.surface_id = kBoardId;
    out.optics = scene_.board.optics;
  } else {
    out.surface_id = hit->id;
    out.surface = scene_.surface(hit->id);
    if (out.surface) out.optics = out.surface->optics;
  }
  return out;
}

BeamHit World::trace_beam_at(double time_s) const {
  const BeamState s = beam_state_at(time_s);
  return trace_beam(s.ptu.pan_rad, s.ptu.tilt_rad, time_s);
}

std::vector<PersonState> World::people_at(double time_s) const {
  std::vector<PersonState> out;
  const Eigen::Vector3d up(0, -1, 0);
  for (const auto& tl : impl_->people) {
    const PersonSpec& p = *tl.spec;
    PersonState st;
    st.id = p.id;
    double t = std::max(0.0, time_s - p.start_time_s);
    if (tl.cycle_s > 0) t = std::fmod(t, tl.cycle_s);
    const WalkSegment* seg = &tl.segments.back();
    for (const auto& s : tl.segments) {
      if (t < s.t1) {
        seg = &s;
        break;
      }
    }
    const double span = seg->t1 - seg->t0;
    const double a = span > 0 && span < 1e299 ? std::clamp((t - seg->t0) / span, 0.0, 1.0) : 0.0;
    st.feet_world = seg->from + a * (seg->to - seg->from);
    st.walking = (seg->to - seg->from).norm() > 1e-9 && time_s >= p.start_time_s;
    st.facing_world = seg->facing;
    st.head_world = st.feet_world + up * (p.height_m - p.head_radius_m);
    st.mouth_world =
        st.head_world + st.facing_world * (0.9 * p.head_radius_m) - up * (0.35 * p.head_radius_m);
    for (const auto& iv : p.talking)
      if (time_s >= iv.start_s && time_s < iv.end_s) st.talking = true;
    st.visible = true;
    out.push_back(st);
  }
  return out;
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
