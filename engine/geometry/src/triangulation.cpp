#include "ldv/geometry/triangulation.h"

#include <Eigen/Dense>

namespace ldv::geom {

Ray3 camera_ray_in_ldv(const RigExtrinsics& rig, const Intrinsics& k, double cam_pan_rad,
                       double cam_tilt_rad, const Eigen::Vector2d& pixel) {
  const Rigid3 ldv_from_cam = ldv_from_camera(rig, cam_pan_rad, cam_tilt_rad);
  return {ldv_from_cam.translation, (ldv_from_cam.rotation * unproject(k, pixel)).normalized()};
}

std::optional<Triangulation> triangulate(const Ray3& cam, const Ray3& laser) {
  const Eigen::Vector3d& u = cam.direction;
  const Eigen::Vector3d& r = laser.direction;
  const Eigen::Vector3d w = u.cross(r);
  if (w.norm() < 1e-12) return std::nullopt;
  Eigen::Matrix3d a;
  a.col(0) = u;
  a.col(1) = -r;
  a.col(2) = w;
  const Eigen::Vector3d x = a.colPivHouseholderQr().solve(laser.origin - cam.origin);
  if (!(x(0) > 0.0) || !(x(1) > 0.0)) return std::nullopt;
  Triangulation t;
  const Eigen::Vector3d on_cam = cam.origin + x(0) * u;
  const Eigen::Vector3d on_laser = laser.origin + x(1) * r;
  t.point_in_ldv = 0.5 * (on_cam + on_laser);
  t.distance_m = (t.point_in_ldv - laser.origin).norm();
  t.ray_gap_m = std::abs(x(2)) * w.norm();
  t.t_camera_m = x(0);
  t.t_laser_m = x(1);
  return t;
}

std::optional<Triangulation> triangulate_spot(const RigExtrinsics& rig, const Intrinsics& k,
                                              double cam_pan_rad, double cam_tilt_rad,
                                              double ptu_pan_rad, double ptu_tilt_rad,
                                              const Eigen::Vector2d& spot_pixel) {
  const auto ray = laser_ray(rig, ptu_pan_rad, ptu_tilt_rad);
  if (!ray) return std::nullopt;
  return triangulate(camera_ray_in_ldv(rig, k, cam_pan_rad, cam_tilt_rad, spot_pixel),
                     {ray->virtual_source_in_ldv, ray->direction_in_ldv});
}

}  // namespace ldv::geom
