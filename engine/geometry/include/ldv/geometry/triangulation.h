#pragma once
// Triangulation of the camera ray through the laser spot against the mirrored laser ray (eqs. 6-7).
#include <optional>

#include "ldv/geometry/camera_model.h"
#include "ldv/geometry/rig.h"

namespace ldv::geom {

struct Ray3 {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;  // unit
};

struct Triangulation {
  Eigen::Vector3d point_in_ldv;  // midpoint of the common perpendicular
  double distance_m = 0.0;       // D = |P - O'_L|: the focus distance along the mirrored beam
  double ray_gap_m = 0.0;        // length of the common perpendicular: a free quality check
  double t_camera_m = 0.0;       // range along the camera ray
  double t_laser_m = 0.0;        // range along the laser ray
};

// Camera ray in L for a (distorted) pixel, given intrinsics at the current zoom and camera angles.
Ray3 camera_ray_in_ldv(const RigExtrinsics& rig, const Intrinsics& k, double cam_pan_rad,
                       double cam_tilt_rad, const Eigen::Vector2d& pixel);

// Solves t_c u - t_l r + c (u x r) = O'_L - T_C. Empty when the rays are (nearly) parallel or the
// point lies behind either origin.
std::optional<Triangulation> triangulate(const Ray3& camera_ray, const Ray3& laser);

std::optional<Triangulation> triangulate_spot(const RigExtrinsics& rig, const Intrinsics& k,
                                              double cam_pan_rad, double cam_tilt_rad,
                                              double ptu_pan_rad, double ptu_tilt_rad,
                                              const Eigen::Vector2d& spot_pixel);

}  // namespace ldv::geom
