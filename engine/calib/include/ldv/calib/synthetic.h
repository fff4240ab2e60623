#pragma once
// Synthetic calibration data from a known rig (pure geometry, no renderer): the ground truth that
// tests and benchmarks compare the solvers against (as COLMAP's scene/synthetic.h does). Engine
// code never uses this.
#include <cstdint>
#include <random>
#include <vector>

#include "ldv/calib/extrinsics.h"
#include "ldv/calib/intrinsics.h"
#include "ldv/geometry/camera_model.h"
#include "ldv/geometry/pointing.h"

namespace ldv::calib::synthetic {

struct Setup {
  geom::RigExtrinsics design;            // what the drawing says (the solvers' starting point)
  geom::RigExtrinsics truth;             // what was built
  ExtrinsicsPrior prior;                 // design + a tape-measured lens-to-mirror distance
  geom::ZoomIntrinsicsTable intrinsics;  // the camera's true intrinsics per zoom
  BoardSpec board;
  double spot_noise_px = 0.3;    // detector noise (paper Table 3: 0.25-0.41 px)
  double corner_noise_px = 0.1;  // checkerboard corner noise
  double ptu_resolution_rad = geom::deg_to_rad(0.012857);  // PTU-D46 fine step
  // The PTU reports its count; the mirror really sits within +-half a count of it (uniform).
  bool ptu_pointing_error = true;
  double lens_measure_sigma_m = 0.001;  // tape measure
  int zoom_max = 16384;
  double focal_min_px = 938.0, focal_max_px = 27450.0;

  int zoom_for_focal(double focal_px) const;
};

// The paper-like rig: LDV beam along +Z onto a 45-degree mirror about 0.15 m away, camera about
// 1 m up the beam axis; truth = design + mounting errors drawn from `rng` (sigmas below).
struct Perturbation {
  double camera_r0_rad = 0.02, ptu_r0_rad = 0.008, mirror_normal_rad = 0.008;
  double camera_t_m = 0.02, ptu_t_m = 0.005, mirror_offset_m = 0.003;
};
Setup make_setup(std::uint32_t seed, const Perturbation& p = {});

// Board placements at the given distances (m from the camera), several lateral positions each,
// `spots_per_side`^2 laser spots per board. Boards are imaged with noisy corners and located by
// solvePnP with the true intrinsics; spots carry detector noise and PTU quantisation.
// `boards` (optional): each placement's corners and solvePnP pose, for the bundle adjustment.
std::vector<SpotObservation> spot_observations(const Setup& s, std::mt19937& rng,
                                               const std::vector<double>& distances_m = {3, 5, 8},
                                               int spots_per_side = 5,
                                               std::vector<BoardObservation>* boards = nullptr);

// One validation measurement: the laser at a surface `distance_m` along the beam, the camera
// turned to it at `zoom`. `truth_distance_m` is the true D; `point_in_ldv` the true 3D point.
struct Measurement {
  double cam_pan_rad = 0, cam_tilt_rad = 0;
  int zoom_position = 0;
  Eigen::Vector2d spot_px = Eigen::Vector2d::Zero();
  double ptu_pan_rad = 0, ptu_tilt_rad = 0;  // reported
  double truth_distance_m = 0;
  Eigen::Vector3d point_in_ldv = Eigen::Vector3d::Zero();
};
// With `surface` (n . p = offset in L) the true point is the beam's hit on that plane instead of
// the point at the target's distance; with `camera` the camera stays at those angles.
struct Plane {
  Eigen::Vector3d normal_in_ldv;
  double offset_m;
};
std::optional<Measurement> measure(const Setup& s, std::mt19937& rng,
                                   const Eigen::Vector3d& target_in_ldv, int zoom,
                                   const std::optional<Plane>& surface = std::nullopt,
                                   const std::optional<geom::PanTilt>& camera = std::nullopt);

// Target `distance_m` from the virtual source along a random direction within `cone_rad` of the
// beam at PTU home.
Eigen::Vector3d random_target(const Setup& s, std::mt19937& rng, double distance_m,
                              double cone_rad);

}  // namespace ldv::calib::synthetic
