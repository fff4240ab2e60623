#include "ldv/geometry/pointing.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ldv::geom {
namespace {

double wrap_pi(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a < -kPi) a += 2.0 * kPi;
  return a;
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

std::optional<PanTilt> solve_pan_tilt_for_vector(const Eigen::Matrix3d& r0,
                                                 const Eigen::Vector3d& v_head,
                                                 const Eigen::Vector3d& v_in_parent, PanTilt hint) {
  // R_pan(a) R_tilt(b) n = v with n = v_head, v = R0^T v_in_parent. R_pan keeps the y component,
  // so b solves  n_y cos b - n_z sin b = v_y, and then a rotates (w_x, w_z) onto (v_x, v_z).
  const Eigen::Vector3d n = v_head.normalized();
  const Eigen::Vector3d v = (r0.transpose() * v_in_parent).normalized();
  const double rho = std::hypot(n.y(), n.z());
  if (rho < 1e-12) return std::nullopt;
  const double c = v.y() / rho;
  if (std::abs(c) > 1.0 + 1e-12) return std::nullopt;
  const double phi = std::atan2(n.z(), n.y());
  const double base = std::acos(std::clamp(c, -1.0, 1.0));
  std::optional<PanTilt> best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (double sign : {1.0, -1.0}) {
    const double b = wrap_pi(sign * base - phi);
    const Eigen::Vector3d w = rot_tilt(b) * n;
    const double a = wrap_pi(std::atan2(v.x(), v.z()) - std::atan2(w.x(), w.z()));
    const double cost = std::abs(wrap_pi(a - hint.pan_rad)) + std::abs(wrap_pi(b - hint.tilt_rad));
    if (cost < best_cost) {
      best_cost = cost;
      best = PanTilt{a, b};
    }
  }
  return best;
}

std::optional<InversePointing> point_beam_at(const RigExtrinsics& rig,
                                             const Eigen::Vector3d& target, PanTilt hint,
                                             double tolerance_rad, int max_iterations) {
  PanTilt angles = hint;
  auto ray = laser_ray(rig, angles.pan_rad, angles.tilt_rad);
  // Start from the hit point at the hint (or the PTU centre if the hint misses the mirror).
  Eigen::Vector3d hit = ray ? ray->mirror_hit_in_ldv : Eigen::Vector3d(rig.ptu_t_in_ldv_m);
  const Eigen::Vector3d ez(0, 0, 1);
  InversePointing result;
  for (int it = 1; it <= max_iterations; ++it) {
    const Eigen::Vector3d out = (target - hit).normalized();
    const Eigen::Vector3d n_wanted = (ez - out).normalized();  // reflection of e_z into `out`
    // Either orientation of the plane normal reflects the same way; take the closer angles.
    std::optional<PanTilt> best;
    double best_cost = std::numeric_limits<double>::infinity();
    for (double s : {1.0, -1.0}) {
      auto sol =
          solve_pan_tilt_for_vector(rig.ptu_r0, rig.mirror_normal_in_ptu, s * n_wanted, angles);
      if (!sol) continue;
      const double cost = std::abs(wrap_pi(sol->pan_rad - angles.pan_rad)) +
                          std::abs(wrap_pi(sol->tilt_rad - angles.tilt_rad));
      if (cost < best_cost) {
        best_cost = cost;
        best = sol;
      }
    }
    if (!best) return std::nullopt;
    angles = *best;
    ray = laser_ray(rig, angles.pan_rad, angles.tilt_rad);
    if (!ray) return std::nullopt;
    result.iterations = it;
    result.angular_error_rad =
        angle_between(ray->direction_in_ldv, target - ray->virtual_source_in_ldv);
    const double moved = (ray->mirror_hit_in_ldv - hit).norm();
    hit = ray->mirror_hit_in_ldv;
    if (result.angular_error_rad < tolerance_rad || moved < 1e-15) break;
  }
  result.ptu = angles;
  // The target must be in front of the mirror, along the outgoing beam.
  if ((target - ray->virtual_source_in_ldv).dot(ray->direction_in_ldv) <= 0.0) return std::nullopt;
  return result;
}

EpipolarSegment epipolar_segment(const RigExtrinsics& rig, const Intrinsics& k, double cam_pan_rad,
                                 double cam_tilt_rad, double ptu_pan_rad, double ptu_tilt_rad,
                                 double near_m, double far_m, int samples) {
  EpipolarSegment seg;
  const auto ray = laser_ray(rig, ptu_pan_rad, ptu_tilt_rad);
  if (!ray || samples < 2 || !(near_m > 0.0) || !(far_m > near_m)) return seg;
  const Rigid3 cam_from_ldv = ldv_from_camera(rig, cam_pan_rad, cam_tilt_rad).inverse();
  for (int i = 0; i < samples; ++i) {
    // Uniform in inverse depth: the image of a ray is dense near the vanishing point.
    const double s = double(i) / double(samples - 1);
    const double inv = 1.0 / near_m + s * (1.0 / far_m - 1.0 / near_m);
    const double d = 1.0 / inv;
    const Eigen::Vector3d p = ray->virtual_source_in_ldv + d * ray->direction_in_ldv;
    if (auto px = project(k, cam_from_ldv * p)) {
      seg.pixels.push_back(*px);
      seg.distances_m.push_back(d);
    }
  }
  return seg;
}

}  // namespace ldv::geom
