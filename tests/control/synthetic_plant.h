#pragma once
// A synthetic pointing world for the control tests: the true rig (which calibration only
// approximates), a few axis-aligned rectangles in L (a wall and a box face in front of it, for
// depth jumps), a quantising PTU and a spot "detector" that projects the true hit through the
// true camera with pixel noise. Device time: a PTU slew costs travel + settle, a spot detection
// two frames.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "ldv/control/pointing.h"
#include "ldv/devices/clock.h"
#include "ldv/geometry/rig.h"
#include "ldv/geometry/rotation.h"
#include "ldv/geometry/triangulation.h"

namespace ldv::control::test {

// Rectangle x = const (facing the rig), y in [y0, y1], z in [z0, z1], all in L.
struct Panel {
  double x_m, y0, y1, z0, z1;
};

inline geom::RigExtrinsics nominal_rig() {
  geom::RigExtrinsics rig;
  rig.ptu_t_in_ldv_m = Eigen::Vector3d(0.0, 0.0, 0.15);
  rig.ptu_r0 = geom::rot_pan(geom::deg_to_rad(-45.0));
  rig.mirror_normal_in_ptu = Eigen::Vector3d(0, 0, -1);
  rig.mirror_offset_in_ptu_m = 0.02;
  rig.camera_r0 = geom::rot_pan(geom::deg_to_rad(90.0));
  rig.camera_t_in_ldv_m = Eigen::Vector3d(0.0, 0.0, 1.15);
  return rig;
}

class SyntheticPlant final : public PointingPlant {
 public:
  SyntheticPlant(std::shared_ptr<FastClock> clock, geom::RigExtrinsics true_rig, CameraPose camera,
                 std::vector<Panel> panels, unsigned seed)
      : clock_(std::move(clock)),
        rig_(true_rig),
        cam_(camera),
        panels_(std::move(panels)),
        rng_(seed) {}

  double noise_px = 0.2;
  // A fixed offset of the detected spot per PTU count pair, like a speckle grain pattern (the
  // same for every look at one pair); none when 0.
  double pair_bias_px = 0.0;
  double resolution_rad = geom::deg_to_rad(0.012857);
  int moves = 0;
  int searches = 0;

  Status move_ptu(geom::PanTilt t, std::stop_token) override {
    const geom::PanTilt q{std::round(t.pan_rad / resolution_rad) * resolution_rad,
                          std::round(t.tilt_rad / resolution_rad) * resolution_rad};
    const double travel =
        std::max(std::abs(q.pan_rad - at_.pan_rad), std::abs(q.tilt_rad - at_.tilt_rad));
    clock_->sleep_for(0.03 + travel / 0.5 + 0.05);
    at_ = q;
    ++moves;
    return {};
  }
  Result<geom::PanTilt> ptu_position() override { return at_; }
  geom::PanTilt ptu_resolution() const override { return {resolution_rad, resolution_rad}; }
  Result<Eigen::Vector2d> find_spot(const geom::EpipolarSegment&, std::stop_token) override {
    clock_->sleep_for(2.0 / 30.0);
    ++searches;
    auto px = true_spot_px(at_);
    if (!px) return Status(StatusCode::device_error, "no spot");
    std::normal_distribution<double> n(0.0, noise_px);
    Eigen::Vector2d bias(0, 0);
    if (pair_bias_px > 0) {
      const auto cp = static_cast<long long>(std::llround(at_.pan_rad / resolution_rad));
      const auto ct = static_cast<long long>(std::llround(at_.tilt_rad / resolution_rad));
      const double angle = static_cast<double>((cp * 7919 + ct * 104729) % 360) * geom::kPi / 180;
      bias = pair_bias_px * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    }
    return Eigen::Vector2d(px->x() + bias.x() + n(rng_), px->y() + bias.y() + n(rng_));
  }

  void set_ptu(geom::PanTilt p) { at_ = p; }
  geom::PanTilt ptu() const { return at_; }

  // First panel the beam meets.
  std::optional<Eigen::Vector3d> hit(geom::PanTilt p) const {
    const auto ray = geom::laser_ray(rig_, p.pan_rad, p.tilt_rad);
    if (!ray) return std::nullopt;
    return cast(ray->virtual_source_in_ldv, ray->direction_in_ldv);
  }
  std::optional<Eigen::Vector3d> cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    std::optional<Eigen::Vector3d> best;
    double best_t = 1e18;
    for (const Panel& pl : panels_) {
      if (std::abs(d.x()) < 1e-12) continue;
      const double t = (pl.x_m - o.x()) / d.x();
      if (!(t > 0.3) || t >= best_t) continue;
      const Eigen::Vector3d p = o + t * d;
      if (p.y() < pl.y0 || p.y() > pl.y1 || p.z() < pl.z0 || p.z() > pl.z1) continue;
      best_t = t;
      best = p;
    }
    return best;
  }
  // True pixel of the spot, if the camera sees it (in the image and not occluded).
  std::optional<Eigen::Vector2d> true_spot_px(geom::PanTilt p) const {
    const auto h = hit(p);
    if (!h) return std::nullopt;
    const geom::Rigid3 ldv_from_cam = geom::ldv_from_camera(rig_, cam_.pan_rad, cam_.tilt_rad);
    const Eigen::Vector3d to = *h - ldv_from_cam.translation;
    const auto seen = cast(ldv_from_cam.translation, to.normalized());
    if (!seen || (*seen - *h).norm() > 1e-3) return std::nullopt;
    auto px = geom::project(cam_.intrinsics, ldv_from_cam.inverse() * *h);
    if (!px || !geom::in_image(cam_.intrinsics, *px)) return std::nullopt;
    return px;
  }
  // The surface point the camera sees at a pixel (truth).
  std::optional<Eigen::Vector3d> seen_at(const Eigen::Vector2d& px) const {
    const geom::Ray3 r =
        geom::camera_ray_in_ldv(rig_, cam_.intrinsics, cam_.pan_rad, cam_.tilt_rad, px);
    return cast(r.origin, r.direction);
  }

 private:
  std::shared_ptr<FastClock> clock_;
  geom::RigExtrinsics rig_;
  CameraPose cam_;
  std::vector<Panel> panels_;
  std::mt19937 rng_;
  geom::PanTilt at_;
};

}  // namespace ldv::control::test
