#include "ldv/control/interlock.h"

#include <algorithm>
#include <cmath>

namespace ldv::control {
namespace {

// Liang-Barsky: does segment a-b meet the rectangle?
bool segment_meets_rect(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const PixelRect& r) {
  double t0 = 0, t1 = 1;
  const Eigen::Vector2d d = b - a;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {a.x() - r.x0_px, r.x1_px - a.x(), a.y() - r.y0_px, r.y1_px - a.y()};
  for (int i = 0; i < 4; ++i) {
    if (std::abs(p[i]) < 1e-12) {
      if (q[i] < 0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  return true;
}

PixelRect inflate(const PixelRect& r, double m) {
  return {std::min(r.x0_px, r.x1_px) - m, std::min(r.y0_px, r.y1_px) - m,
          std::max(r.x0_px, r.x1_px) + m, std::max(r.y0_px, r.y1_px) + m};
}

}  // namespace

SafetyInterlock::SafetyInterlock(geom::RigExtrinsics rig, InterlockOptions options)
    : rig_(std::move(rig)), o_(options) {}

void SafetyInterlock::set_rig(geom::RigExtrinsics rig) {
  std::lock_guard lock(mutex_);
  rig_ = std::move(rig);
}
void SafetyInterlock::add_no_go(KeepOutZone zone) {
  std::lock_guard lock(mutex_);
  no_go_.push_back(std::move(zone));
}
void SafetyInterlock::clear_no_go() {
  std::lock_guard lock(mutex_);
  no_go_.clear();
}
void SafetyInterlock::set_persons(std::vector<KeepOutZone> persons) {
  std::lock_guard lock(mutex_);
  persons_ = std::move(persons);
}
std::vector<KeepOutZone> SafetyInterlock::no_go_zones() const {
  std::lock_guard lock(mutex_);
  return no_go_;
}
std::vector<KeepOutZone> SafetyInterlock::person_zones() const {
  std::lock_guard lock(mutex_);
  return persons_;
}

double SafetyInterlock::max_focal_px() const {
  double f = 1.0;
  for (const auto* list : {&no_go_, &persons_})
    for (const auto& z : *list)
      f = std::max(f, std::max(z.camera.intrinsics.fx_px, z.camera.intrinsics.fy_px));
  return f;
}

std::optional<std::string> SafetyInterlock::crossed(geom::PanTilt ptu) const {
  const auto ray = geom::laser_ray(rig_, ptu.pan_rad, ptu.tilt_rad);
  if (!ray) return std::nullopt;  // the beam misses the mirror: it goes nowhere near the scene
  const int n = std::max(2, o_.beam_samples);
  for (const auto* list : {&persons_, &no_go_}) {
    for (const auto& z : *list) {
      const geom::Rigid3 ldv_from_cam =
          geom::ldv_from_camera(rig_, z.camera.pan_rad, z.camera.tilt_rad);
      const geom::Rigid3 cam_from_ldv = ldv_from_cam.inverse();
      const PixelRect r = inflate(z.rect_px, o_.margin_px);
      // The beam points whose range from the camera lies in [near_m, far_m]: r(t)^2 =
      // t^2 + 2 b t + c along the beam, so the stretches are found exactly (at most two, when
      // the beam starts inside the near sphere it leaves it once; the far sphere bounds it).
      const Eigen::Vector3d sc = ray->virtual_source_in_ldv - ldv_from_cam.translation;
      const double b = ray->direction_in_ldv.dot(sc), c = sc.squaredNorm();
      const auto sphere = [&](double radius) -> std::optional<std::pair<double, double>> {
        const double disc = b * b - (c - radius * radius);
        if (!(disc > 0)) return std::nullopt;
        return std::pair{-b - std::sqrt(disc), -b + std::sqrt(disc)};
      };
      double lo = o_.beam_near_m, hi = o_.beam_far_m;
      if (std::isfinite(z.far_m)) {
        const auto f = sphere(z.far_m);
        if (!f) continue;
        lo = std::max(lo, f->first);
        hi = std::min(hi, f->second);
      }
      std::vector<std::pair<double, double>> stretches{{lo, hi}};
      if (z.near_m > 0)
        if (const auto nr = sphere(z.near_m))
          stretches = {{lo, std::min(hi, nr->first)}, {std::max(lo, nr->second), hi}};
      for (const auto& [t0, t1] : stretches) {
        if (!(t1 > t0)) continue;
        std::optional<Eigen::Vector2d> prev;
        for (int i = 0; i < n; ++i) {
          const double u = double(i) / (n - 1);
          const double t = 1.0 / (1.0 / t0 + u * (1.0 / t1 - 1.0 / t0));
          const Eigen::Vector3d pc =
              cam_from_ldv * (ray->virtual_source_in_ldv + t * ray->direction_in_ldv);
          // Project without distortion so points far outside the image stay monotone; the
          // margin covers the distortion inside it.
          std::optional<Eigen::Vector2d> px;
          if (pc.z() > 1e-6)
            px = Eigen::Vector2d(
                z.camera.intrinsics.fx_px * pc.x() / pc.z() + z.camera.intrinsics.cx_px,
                z.camera.intrinsics.fy_px * pc.y() / pc.z() + z.camera.intrinsics.cy_px);
          if (px && prev && segment_meets_rect(*prev, *px, r)) return z.label;
          if (px && !prev && segment_meets_rect(*px, *px, r)) return z.label;
          prev = px;
        }
      }
    }
  }
  return std::nullopt;
}

bool SafetyInterlock::beam_in_view(geom::PanTilt ptu, const CameraPose& camera, double near_m,
                                   double far_m, double margin_px) const {
  geom::RigExtrinsics rig;
  {
    std::lock_guard lock(mutex_);
    rig = rig_;
  }
  const auto ray = geom::laser_ray(rig, ptu.pan_rad, ptu.tilt_rad);
  if (!ray || !(far_m > near_m) || !(near_m >= 0)) return false;
  const geom::Rigid3 ldv_from_cam = geom::ldv_from_camera(rig, camera.pan_rad, camera.tilt_rad);
  const geom::Rigid3 cam_from_ldv = ldv_from_cam.inverse();
  // Camera range along the beam: r(t)^2 = t^2 + 2 b t + c; the stretch r in [near, far].
  const Eigen::Vector3d sc = ray->virtual_source_in_ldv - ldv_from_cam.translation;
  const double b = ray->direction_in_ldv.dot(sc), c = sc.squaredNorm();
  const double disc_far = b * b - (c - far_m * far_m);
  if (!(disc_far > 0)) return false;
  const double t_hi = -b + std::sqrt(disc_far);
  const double disc_near = b * b - (c - near_m * near_m);
  const double t_lo = std::max(0.0, disc_near > 0 ? -b + std::sqrt(disc_near) : 0.0);
  if (!(t_hi > t_lo)) return false;
  const auto& k = camera.intrinsics;
  const int n = 16;
  for (int i = 0; i < n; ++i) {
    const double t = t_lo + (t_hi - t_lo) * double(i) / (n - 1);
    const Eigen::Vector3d pc =
        cam_from_ldv * (ray->virtual_source_in_ldv + t * ray->direction_in_ldv);
    if (!(pc.z() > 1e-6)) return false;
    const double u = k.fx_px * pc.x() / pc.z() + k.cx_px, v = k.fy_px * pc.y() / pc.z() + k.cy_px;
    if (u < margin_px || v < margin_px || u > k.width_px - margin_px || v > k.height_px - margin_px)
      return false;
  }
  return true;
}

Status SafetyInterlock::check_pose(geom::PanTilt ptu) const {
  std::lock_guard lock(mutex_);
  if (auto z = crossed(ptu))
    return {StatusCode::out_of_range, "interlock: the beam would cross " + *z};
  return {};
}

Status SafetyInterlock::check_slew(geom::PanTilt from, geom::PanTilt to) const {
  std::lock_guard lock(mutex_);
  if (no_go_.empty() && persons_.empty()) return {};
  // The beam turns by at most twice the mirror's turn: sample so its image moves < margin.
  const double span =
      std::max(std::abs(to.pan_rad - from.pan_rad), std::abs(to.tilt_rad - from.tilt_rad));
  const double step = o_.margin_px / (2.0 * max_focal_px());
  const int n = std::clamp(static_cast<int>(std::ceil(span / step)) + 1, 2, o_.max_slew_samples);
  for (int i = 0; i < n; ++i) {
    const double s = double(i) / (n - 1);
    const geom::PanTilt p{from.pan_rad + s * (to.pan_rad - from.pan_rad),
                          from.tilt_rad + s * (to.tilt_rad - from.tilt_rad)};
    if (auto z = crossed(p)) {
      return {StatusCode::out_of_range,
              std::string("interlock: the beam would cross ") + *z +
                  (i == n - 1 ? " at the destination" : " during the slew")};
    }
  }
  return {};
}

namespace {
// Moves of at most this many counts on each axis are "small": their path, whatever the axis
// speeds, stays inside the box between start and end.
constexpr double kSmallMoveCounts = 4.0;

bool small_move(geom::PanTilt from, geom::PanTilt to, geom::PanTilt resolution) {
  return resolution.pan_rad > 0 && resolution.tilt_rad > 0 &&
         std::abs(to.pan_rad - from.pan_rad) <= kSmallMoveCounts * resolution.pan_rad + 1e-12 &&
         std::abs(to.tilt_rad - from.tilt_rad) <= kSmallMoveCounts * resolution.tilt_rad + 1e-12;
}

// The path check for a slew. A small move may run at any speeds: its box's four edges are
// checked (a zone, much larger than the box, that reaches inside it crosses an edge).
Status check_path(const SafetyInterlock& interlock, geom::PanTilt from, geom::PanTilt to,
                  bool small) {
  if (!small) return interlock.check_slew(from, to);
  for (const geom::PanTilt corner :
       {geom::PanTilt{to.pan_rad, from.tilt_rad}, geom::PanTilt{from.pan_rad, to.tilt_rad}}) {
    if (Status s = interlock.check_slew(from, corner); !s.ok()) return s;
    if (Status s = interlock.check_slew(corner, to); !s.ok()) return s;
  }
  return {};
}

// Slew from `from` (its path already checked by the caller): proportional speeds for a straight
// path, except that a small move keeps speeds that are fast enough.
Status slew(PanTiltUnit& ptu, geom::PanTilt from, geom::PanTilt target, double speed_rad_s,
            bool small, const WhileMoving& while_moving, PtuSpeeds* speeds) {
  const double dp = std::abs(target.pan_rad - from.pan_rad);
  const double dt = std::abs(target.tilt_rad - from.tilt_rad);
  const double big = std::max(dp, dt);
  std::optional<geom::PanTilt> want;
  if (small) {
    const bool fast_enough = speeds && speeds->set_rad_s &&
                             speeds->set_rad_s->pan_rad >= 0.1 * speed_rad_s &&
                             speeds->set_rad_s->tilt_rad >= 0.1 * speed_rad_s;
    if (!fast_enough) want = geom::PanTilt{speed_rad_s, speed_rad_s};
  } else if (big > 0) {
    // Proportional speeds: both axes arrive together, so the path is the checked straight line.
    // (Always sent: a device that reconnected may have forgotten them.)
    want = geom::PanTilt{std::max(speed_rad_s * dp / big, 1e-3),
                         std::max(speed_rad_s * dt / big, 1e-3)};
  }
  if (want) {
    if (speeds) speeds->set_rad_s.reset();  // unknown until the device confirms
    if (Status s = ptu.set_speed(want->pan_rad, want->tilt_rad); !s.ok()) return s;
    if (speeds) speeds->set_rad_s = want;
  }
  if (Status s = ptu.move_to(target.pan_rad, target.tilt_rad); !s.ok()) return s;
  if (while_moving) while_moving();
  return ptu.await_motion();
}

geom::PanTilt resolution_of(PanTiltUnit& ptu, PtuSpeeds* speeds) {
  // Only callers that keep speeds take the small-move path (they also keep the PTU's limits).
  if (!speeds) return {};
  if (!speeds->resolution) {
    auto lim = ptu.limits();
    if (!lim) return {};
    speeds->resolution = geom::PanTilt{lim->pan_resolution_rad, lim->tilt_resolution_rad};
  }
  return *speeds->resolution;
}
}  // namespace

Status move_ptu_safely(PanTiltUnit& ptu, const SafetyInterlock& interlock, geom::PanTilt target,
                       double speed_rad_s, std::stop_token stop, const WhileMoving& while_moving,
                       PtuSpeeds* speeds) {
  if (stop.stop_requested()) return {StatusCode::cancelled, "move cancelled"};
  auto from = ptu.position();
  if (!from) return from.status();
  const bool small = small_move(*from, target, resolution_of(ptu, speeds));
  if (Status s = check_path(interlock, *from, target, small); !s.ok()) return s;
  return slew(ptu, *from, target, speed_rad_s, small, while_moving, speeds);
}

Status move_ptu_blanking(PanTiltUnit& ptu, Vibrometer& ldv, const SafetyInterlock& interlock,
                         geom::PanTilt target, double speed_rad_s, std::stop_token stop,
                         const WhileMoving& while_moving, PtuSpeeds* speeds) {
  if (stop.stop_requested()) return {StatusCode::cancelled, "move cancelled"};
  auto from = ptu.position();
  if (!from) return from.status();
  const bool small = small_move(*from, target, resolution_of(ptu, speeds));
  const double limit = interlock.options().blank_slews_over_rad;
  const bool long_slew = limit >= 0 && std::max(std::abs(target.pan_rad - from->pan_rad),
                                                std::abs(target.tilt_rad - from->tilt_rad)) > limit;
  if (!long_slew && check_path(interlock, *from, target, small).ok())
    return slew(ptu, *from, target, speed_rad_s, small, while_moving, speeds);
  // The slew would sweep the beam over a zone, or over people no camera sees: it may still end
  // somewhere safe.
  if (Status s = interlock.check_pose(target); !s.ok()) return s;
  auto laser = ldv.laser_on();
  if (!laser) return laser.status();
  if (*laser)
    if (Status s = ldv.set_laser(false); !s.ok()) return s;  // no beam, no move: nothing to risk
  if (Status s = slew(ptu, *from, target, speed_rad_s, small, while_moving, speeds); !s.ok())
    return s;
  return *laser ? ldv.set_laser(true) : Status{};
}

Status enforce_laser(PanTiltUnit& ptu, Vibrometer& ldv, const SafetyInterlock& interlock) {
  auto at = ptu.position();
  Status crossing;
  if (!at) {
    // Where the beam is is unknown: nothing can be proven safe, so the laser goes off.
    crossing = {StatusCode::out_of_range,
                "interlock: PTU position unknown (" + at.status().to_string() + ")"};
  } else {
    crossing = interlock.check_pose(*at);
    if (crossing.ok()) return {};
  }
  if (Status s = ldv.set_laser(false); !s.ok()) return s;
  return crossing;
}

}  // namespace ldv::control
