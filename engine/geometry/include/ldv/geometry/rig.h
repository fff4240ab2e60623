#pragma once
// The rig: LDV, PTZ camera and a mirror on a PTU (paper Fig. 3, NOTES section 1).
//
// Frames:
//   L   LDV: origin at the fore lens, +Z along the emitted beam. All rig geometry is expressed in
//   L. C   PTZ camera: optical centre, OpenCV axes. ldv_from_camera = (R_C, T_C) with
//       R_C = R_C0 R_pan(pan_C) R_tilt(tilt_C)                                   (eq. 2)
//   U   PTU: origin at the pan/tilt rotation centre. ldv_from_ptu = (R_U, T_U) with
//       R_U = R_U0 R_pan(pan_U) R_tilt(tilt_U)                                   (eq. 3)
//       The mirror is fixed to U as the plane { p : n_U . p = d_U } and need NOT pass through
//       U's origin (d_U != 0 is the paper's off-centre mirror).
//   L'  mirrored LDV: L reflected in the current mirror plane. Its origin is the virtual source
//       O'_L; the outgoing beam is the ray O'_L + t r. Reflection keeps lengths, so the optical
//       path fore lens -> mirror -> P equals |P - O'_L|: the focus distance D.
// Templated on the scalar so Ceres can differentiate the same model in calibration.
#include <optional>

#include "ldv/geometry/rotation.h"

namespace ldv::geom {

template <typename T>
struct RigExtrinsicsT {
  using Mat3 = Eigen::Matrix<T, 3, 3>;
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  Mat3 camera_r0 = Mat3::Identity();                   // R_C0
  Vec3 camera_t_in_ldv_m = Vec3::Zero();               // T_C: camera optical centre in L
  Mat3 ptu_r0 = Mat3::Identity();                      // R_U0
  Vec3 ptu_t_in_ldv_m = Vec3::Zero();                  // T_U: PTU rotation centre in L
  Vec3 mirror_normal_in_ptu = Vec3(T(0), T(0), T(1));  // n_U, unit
  T mirror_offset_in_ptu_m = T(0);  // d_U: signed distance of the plane from U's origin
};
using RigExtrinsics = RigExtrinsicsT<double>;

template <typename T>
struct LaserRayT {
  Eigen::Matrix<T, 3, 1> virtual_source_in_ldv;  // O'_L
  Eigen::Matrix<T, 3, 1> direction_in_ldv;       // r, unit
  Eigen::Matrix<T, 3, 1> mirror_hit_in_ldv;      // M: where the beam meets the mirror
  Eigen::Matrix<T, 3, 1> mirror_normal_in_ldv;   // n, unit, facing the LDV (n . e_z < 0)
  T lens_to_mirror_m;                            // |M - O_L|
};
using LaserRay = LaserRayT<double>;

// Mirror plane in L for the given PTU angles: n . p = d, with n facing the LDV.
template <typename T>
void mirror_plane_in_ldv(const RigExtrinsicsT<T>& rig, const T& ptu_pan_rad, const T& ptu_tilt_rad,
                         Eigen::Matrix<T, 3, 1>* normal, T* offset) {
  const Eigen::Matrix<T, 3, 3> r_u = pan_tilt_rotation(rig.ptu_r0, ptu_pan_rad, ptu_tilt_rad);
  Eigen::Matrix<T, 3, 1> n = r_u * rig.mirror_normal_in_ptu.normalized();
  T d = rig.mirror_offset_in_ptu_m + n.dot(rig.ptu_t_in_ldv_m);
  if (n.z() > T(0)) {  // orient towards the LDV so the sign of d is meaningful (d < 0 in front)
    n = -n;
    d = -d;
  }
  *normal = n;
  *offset = d;
}

// The outgoing laser ray for the given PTU angles. The beam leaves O_L = 0 along e_z.
// Returns false (ray untouched) when the beam misses the mirror plane (parallel or behind).
template <typename T>
bool laser_ray(const RigExtrinsicsT<T>& rig, const T& ptu_pan_rad, const T& ptu_tilt_rad,
               LaserRayT<T>* ray) {
  Eigen::Matrix<T, 3, 1> n;
  T d;
  mirror_plane_in_ldv(rig, ptu_pan_rad, ptu_tilt_rad, &n, &d);
  const T nz = n.z();
  if (!(nz < T(-1e-9))) return false;
  const T t_hit = d / nz;  // e_z . n * t = d
  if (!(t_hit > T(0))) return false;
  const Eigen::Matrix<T, 3, 1> ez(T(0), T(0), T(1));
  ray->mirror_hit_in_ldv = t_hit * ez;
  ray->direction_in_ldv = ez - T(2) * nz * n;
  ray->virtual_source_in_ldv = T(2) * d * n;  // mirror image of the origin in n.p = d
  ray->mirror_normal_in_ldv = n;
  ray->lens_to_mirror_m = t_hit;
  return true;
}

inline std::optional<LaserRay> laser_ray(const RigExtrinsics& rig, double ptu_pan_rad,
                                         double ptu_tilt_rad) {
  LaserRay ray;
  if (!laser_ray<double>(rig, ptu_pan_rad, ptu_tilt_rad, &ray)) return std::nullopt;
  return ray;
}

// ldv_from_camera for the camera's current pan/tilt.
inline Rigid3 ldv_from_camera(const RigExtrinsics& rig, double cam_pan_rad, double cam_tilt_rad) {
  return {pan_tilt_rotation<double>(rig.camera_r0, cam_pan_rad, cam_tilt_rad),
          rig.camera_t_in_ldv_m};
}

// ldv_from_ptu for the PTU's current pan/tilt.
inline Rigid3 ldv_from_ptu(const RigExtrinsics& rig, double ptu_pan_rad, double ptu_tilt_rad) {
  return {pan_tilt_rotation<double>(rig.ptu_r0, ptu_pan_rad, ptu_tilt_rad), rig.ptu_t_in_ldv_m};
}

// Mirror image of a point in the plane n . p = d (an involution).
inline Eigen::Vector3d reflect_point(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double d) {
  return p - 2.0 * (n.dot(p) - d) * n;
}

// Optical path LDV fore lens -> mirror -> P, measured along the physical beam. Equals
// |P - O'_L| when P lies on the outgoing ray.
inline double optical_path_m(const LaserRay& ray, const Eigen::Vector3d& point_in_ldv) {
  return ray.lens_to_mirror_m + (point_in_ldv - ray.mirror_hit_in_ldv).norm();
}

}  // namespace ldv::geom
