// Shared pieces of the extrinsic calibration that need no solver: the spot's 3D point, residual
// statistics, the gauge and comparisons against a reference rig.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "ldv/calib/extrinsics.h"

namespace ldv::calib {
namespace {

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double rotation_angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle();
}

geom::RigExtrinsics rotate_about_beam(const geom::RigExtrinsics& rig, double phi) {
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  geom::RigExtrinsics out = rig;
  out.camera_r0 = rz * rig.camera_r0;
  out.camera_t_in_ldv_m = rz * rig.camera_t_in_ldv_m;
  out.ptu_r0 = rz * rig.ptu_r0;
  out.ptu_t_in_ldv_m = rz * rig.ptu_t_in_ldv_m;
  return out;
}

}  // namespace

BoardPlane board_plane(const geom::Rigid3& camera_from_board) {
  BoardPlane p;
  p.normal_in_camera = camera_from_board.rotation.col(2);
  p.offset_m = p.normal_in_camera.dot(camera_from_board.translation);
  if (p.offset_m < 0.0) {
    p.normal_in_camera = -p.normal_in_camera;
    p.offset_m = -p.offset_m;
  }
  return p;
}

std::optional<Eigen::Vector3d> spot_point_in_camera(const SpotObservation& obs) {
  const Eigen::Vector3d u = geom::unproject(obs.intrinsics, obs.spot_px);
  const double den = obs.board.normal_in_camera.dot(u);
  if (std::abs(den) < 1e-9) return std::nullopt;
  const double t = obs.board.offset_m / den;
  if (!(t > 0.0)) return std::nullopt;
  return Eigen::Vector3d(t * u);
}

ResidualStats residual_stats(const geom::RigExtrinsics& rig,
                             const std::vector<SpotObservation>& obs) {
  ResidualStats s;
  double sum2_px = 0.0, sum2_m = 0.0;
  for (const SpotObservation& o : obs) {
    const auto ray = geom::laser_ray(rig, o.ptu_pan_rad, o.ptu_tilt_rad);
    const geom::Rigid3 ldv_from_cam = geom::ldv_from_camera(rig, o.cam_pan_rad, o.cam_tilt_rad);
    if (!ray) {
      s.per_observation_px.push_back(std::numeric_limits<double>::infinity());
      continue;
    }
    const geom::Rigid3 cam_from_ldv = ldv_from_cam.inverse();
    const Eigen::Vector3d origin = cam_from_ldv * ray->virtual_source_in_ldv;
    const Eigen::Vector3d dir = cam_from_ldv.rotation * ray->direction_in_ldv;
    const double den = o.board.normal_in_camera.dot(dir);
    double px_err = std::numeric_limits<double>::infinity();
    if (std::abs(den) > 1e-12) {
      const double t = (o.board.offset_m - o.board.normal_in_camera.dot(origin)) / den;
      if (auto px = geom::project(o.intrinsics, origin + t * dir))
        px_err = (*px - o.spot_px).norm();
    }
    s.per_observation_px.push_back(px_err);
    if (auto p_cam = spot_point_in_camera(o)) {
      const Eigen::Vector3d p = ldv_from_cam * *p_cam;
      const Eigen::Vector3d w = p - ray->virtual_source_in_ldv;
      sum2_m += (w - w.dot(ray->direction_in_ldv) * ray->direction_in_ldv).squaredNorm();
    }
    if (std::isfinite(px_err)) {
      sum2_px += px_err * px_err;
      s.max_px = std::max(s.max_px, px_err);
      ++s.count;
    }
  }
  if (s.count > 0) {
    s.rms_px = std::sqrt(sum2_px / s.count);
    s.rms_ray_distance_m = std::sqrt(sum2_m / s.count);
  }
  return s;
}

double lens_to_mirror_at_home_m(const geom::RigExtrinsics& rig) {
  const auto ray = geom::laser_ray(rig, 0.0, 0.0);
  return ray ? ray->lens_to_mirror_m : std::numeric_limits<double>::quiet_NaN();
}

double ptu_roll_about_beam_rad(const geom::RigExtrinsics& rig, const geom::RigExtrinsics& design) {
  const Eigen::AngleAxisd aa(rig.ptu_r0 * design.ptu_r0.transpose());
  return aa.angle() * aa.axis().z();
}

geom::RigExtrinsics align_gauge(const geom::RigExtrinsics& reference,
                                const geom::RigExtrinsics& like,
                                const geom::RigExtrinsics& design) {
  // The roll coordinate moves one-for-one with a turn about +Z to first order; a few Newton steps
  // make it exact.
  const double want = ptu_roll_about_beam_rad(like, design);
  geom::RigExtrinsics out = reference;
  double phi = 0.0;
  for (int i = 0; i < 8; ++i) {
    const double err = want - ptu_roll_about_beam_rad(out, design);
    if (std::abs(err) < 1e-13) break;
    phi += err;
    out = rotate_about_beam(reference, phi);
  }
  return out;
}

double ExtrinsicsErrors::max_rotation_mrad() const {
  return std::max({camera_r0_mrad, ptu_r0_mrad, mirror_normal_mrad, home_beam_direction_mrad});
}

double ExtrinsicsErrors::max_translation_mm() const {
  return std::max(
      {camera_t_mm, ptu_t_mm, mirror_offset_mm, lens_to_mirror_mm, home_virtual_source_mm});
}

ExtrinsicsErrors compare_extrinsics(const geom::RigExtrinsics& estimate,
                                    const geom::RigExtrinsics& reference_in,
                                    const geom::RigExtrinsics& design) {
  const geom::RigExtrinsics ref = align_gauge(reference_in, estimate, design);
  ExtrinsicsErrors e;
  e.camera_r0_mrad = 1e3 * rotation_angle(estimate.camera_r0, ref.camera_r0);
  e.ptu_r0_mrad = 1e3 * rotation_angle(estimate.ptu_r0, ref.ptu_r0);
  const Eigen::Vector3d ne = estimate.mirror_normal_in_ptu.normalized();
  Eigen::Vector3d nr = ref.mirror_normal_in_ptu.normalized();
  double dr = ref.mirror_offset_in_ptu_m;
  if (ne.dot(nr) < 0.0) {  // the same plane with the opposite normal
    nr = -nr;
    dr = -dr;
  }
  e.mirror_normal_mrad = 1e3 * angle_between(ne, nr);
  e.mirror_offset_mm = 1e3 * std::abs(estimate.mirror_offset_in_ptu_m - dr);
  e.camera_t_mm = 1e3 * (estimate.camera_t_in_ldv_m - ref.camera_t_in_ldv_m).norm();
  e.ptu_t_mm = 1e3 * (estimate.ptu_t_in_ldv_m - ref.ptu_t_in_ldv_m).norm();
  e.lens_to_mirror_mm =
      1e3 * std::abs(lens_to_mirror_at_home_m(estimate) - lens_to_mirror_at_home_m(ref));
  const auto ray_e = geom::laser_ray(estimate, 0.0, 0.0);
  const auto ray_r = geom::laser_ray(ref, 0.0, 0.0);
  if (ray_e && ray_r) {
    e.home_beam_direction_mrad =
        1e3 * angle_between(ray_e->direction_in_ldv, ray_r->direction_in_ldv);
    e.home_virtual_source_mm =
        1e3 * (ray_e->virtual_source_in_ldv - ray_r->virtual_source_in_ldv).norm();
    const geom::Rigid3 ce = geom::ldv_from_camera(estimate, 0.0, 0.0).inverse();
    const geom::Rigid3 cr = geom::ldv_from_camera(ref, 0.0, 0.0).inverse();
    e.home_beam_in_camera_mrad = 1e3 * angle_between(ce.rotation * ray_e->direction_in_ldv,
                                                     cr.rotation * ray_r->direction_in_ldv);
    e.home_virtual_source_in_camera_mm =
        1e3 * (ce * ray_e->virtual_source_in_ldv - cr * ray_r->virtual_source_in_ldv).norm();
  }
  return e;
}

}  // namespace ldv::calib
