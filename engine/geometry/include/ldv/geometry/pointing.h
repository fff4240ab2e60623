#pragma once
// Inverse pointing (PTU angles that send the beam through a point) and the epipolar segment (the
// image of the laser ray between a near and a far depth), both for the off-centre mirror.
#include <optional>
#include <vector>

#include "ldv/geometry/camera_model.h"
#include "ldv/geometry/rig.h"

namespace ldv::geom {

struct PanTilt {
  double pan_rad = 0.0;
  double tilt_rad = 0.0;
};

struct InversePointing {
  PanTilt ptu;
  double angular_error_rad = 0.0;  // angle between the beam and the direction O'_L -> target
  int iterations = 0;
};

// PTU angles whose outgoing beam passes through target_in_ldv. Because the mirror is off the
// rotation centre, the hit point moves with the angles, so there is no closed form: we alternate
// "normal that reflects e_z towards the target from the current hit point" with a closed-form solve
// of the angles for that normal, which is a contraction because the hit point moves little.
// `hint` picks among the equivalent solutions (the one closest to it). Empty if no solution.
std::optional<InversePointing> point_beam_at(const RigExtrinsics& rig,
                                             const Eigen::Vector3d& target_in_ldv,
                                             PanTilt hint = {}, double tolerance_rad = 1e-12,
                                             int max_iterations = 50);

// Angles (pan, tilt) of a pan-tilt head whose rotated unit vector R0 R_pan R_tilt v_head equals
// the unit vector v_in_parent; picks the solution closest to hint. Empty if unreachable.
std::optional<PanTilt> solve_pan_tilt_for_vector(const Eigen::Matrix3d& r0,
                                                 const Eigen::Vector3d& v_head,
                                                 const Eigen::Vector3d& v_in_parent, PanTilt hint);

struct EpipolarSegment {
  std::vector<Eigen::Vector2d> pixels;  // image of the laser ray, near to far, sampled in 1/depth
  std::vector<double> distances_m;      // D for each sample
};

// Project the laser ray for the given PTU angles into the camera between near and far distances
// (along the mirrored beam). Samples behind the camera are dropped.
EpipolarSegment epipolar_segment(const RigExtrinsics& rig, const Intrinsics& k, double cam_pan_rad,
                                 double cam_tilt_rad, double ptu_pan_rad, double ptu_tilt_rad,
                                 double near_m, double far_m, int samples = 64);

}  // namespace ldv::geom
