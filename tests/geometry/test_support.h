#pragma once
// A plausible rig for geometry tests: LDV beam along +Z of L onto a 45-degree mirror 0.15 m away,
// camera about 1 m to the side; variants are drawn at random around it.
#include <random>

#include "ldv/geometry/rig.h"

namespace ldv::geom::test {

inline RigExtrinsics nominal_rig() {
  RigExtrinsics rig;
  // The PTU sits 0.15 m in front of the lens; its mirror (normal along U's -Z turned 45 degrees
  // about Y) sends the beam along +X of L, which the camera looks along.
  rig.ptu_t_in_ldv_m = Eigen::Vector3d(0.0, 0.0, 0.15);
  rig.ptu_r0 = rot_pan(deg_to_rad(-45.0));
  rig.mirror_normal_in_ptu = Eigen::Vector3d(0, 0, -1);
  rig.mirror_offset_in_ptu_m = 0.02;          // off-centre mirror
  rig.camera_r0 = rot_pan(deg_to_rad(90.0));  // camera +Z along L's +X
  rig.camera_t_in_ldv_m = Eigen::Vector3d(0.0, 0.0, 1.15);
  return rig;
}

inline RigExtrinsics random_rig(std::mt19937& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  RigExtrinsics rig = nominal_rig();
  auto small_rot = [&](double sigma) {
    return rotation_from_axis_angle<double>(Eigen::Vector3d(n01(rng), n01(rng), n01(rng)) * sigma);
  };
  rig.ptu_r0 = rig.ptu_r0 * small_rot(0.03);
  rig.camera_r0 = rig.camera_r0 * small_rot(0.05);
  rig.ptu_t_in_ldv_m += Eigen::Vector3d(n01(rng), n01(rng), n01(rng)) * 0.01;
  rig.camera_t_in_ldv_m += Eigen::Vector3d(n01(rng), n01(rng), n01(rng)) * 0.2;
  rig.mirror_offset_in_ptu_m = std::uniform_real_distribution<double>(0.005, 0.05)(rng);
  rig.mirror_normal_in_ptu =
      (Eigen::Vector3d(0, 0, -1) + 0.05 * Eigen::Vector3d(n01(rng), n01(rng), 0)).normalized();
  return rig;
}

}  // namespace ldv::geom::test
