#pragma once
// Extrinsic calibration of the rig (paper Section III.B): from laser spots seen on a checkerboard
// whose pose the camera measured, recover R_C0, T_C, R_U0, T_U, the mirror normal n_U and offset
// d_U. Two solvers on the same observations:
//   four_step_baseline  the paper's method: R_U0 and n_U taken from the design (the paper's
//                       R_U0 = I), then four linear sub-steps (T_Cx T_Cz T_Ux; T_Cy T_Uy;
//                       R_C0). Also the initializer of
//   solve_joint         all 15 degrees of freedom at once with Ceres (rotations as quaternions on
//                       a manifold, n_U on the sphere, Huber loss on pixel residuals), with
//                       parameter uncertainties from the covariance.
//
// Gauge (what the observations cannot see, fixed explicitly):
//   * Translation along L's +Z: the outgoing beam is the same line wherever the fore lens sits on
//     the incoming beam, so the lens-to-mirror distance at PTU home is the pre-measured value (a
//     prior with the tape measure's sigma; the paper pre-measures it too).
//   * Rotation about L's +Z: turning the whole rig about the incoming beam changes nothing the
//     camera sees. We hold the roll of R_U0 about L's Z at its design value (a hard prior). The
//     paper fixes all of R_U0 = I instead, which also removes two observable degrees of freedom;
//     that bias is what the joint solve removes.
// compare_extrinsics() brings a reference rig into the same gauge before it measures errors.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ldv/geometry/camera_model.h"
#include "ldv/geometry/rig.h"

namespace ldv::calib {

// Board plane in the camera frame, from solvePnP: { x : normal . x = offset_m }, offset > 0.
struct BoardPlane {
  Eigen::Vector3d normal_in_camera = Eigen::Vector3d(0, 0, -1);
  double offset_m = 1.0;
};

// One laser spot on the board: where the camera saw it and where the PTU and the camera pointed.
struct SpotObservation {
  int board_id = 0;  // which board placement (plane shared by its spots)
  double cam_pan_rad = 0.0, cam_tilt_rad = 0.0;
  int zoom_position = 0;
  geom::Intrinsics intrinsics;  // at zoom_position
  Eigen::Vector2d spot_px = Eigen::Vector2d::Zero();
  double ptu_pan_rad = 0.0, ptu_tilt_rad = 0.0;  // as read back from the PTU
  BoardPlane board;
};

// One board placement as the camera saw it (laser off): the detected inner corners and the pose
// solvePnP gave. With these the joint solve can re-estimate the board pose (a bundle adjustment)
// instead of taking solvePnP's plane as exact.
struct BoardObservation {
  int board_id = 0;  // SpotObservation::board_id of the spots on it
  double cam_pan_rad = 0.0, cam_tilt_rad = 0.0;
  int zoom_position = 0;
  geom::Intrinsics intrinsics;                      // at zoom_position
  std::vector<Eigen::Vector2d> corners_px;          // detected, row-major as findChessboardCorners
  std::vector<Eigen::Vector3d> corners_in_board_m;  // the same corners on the board (z = 0)
  geom::Rigid3 camera_from_board;                   // solvePnP
  double reprojection_rms_px = 0.0;                 // solvePnP's (2D) rms over the corners
};

// The board plane of a board pose (normal towards the board, offset > 0).
BoardPlane board_plane(const geom::Rigid3& camera_from_board);

// The spot's 3D point in the camera frame: its camera ray cut with the board plane.
std::optional<Eigen::Vector3d> spot_point_in_camera(const SpotObservation& obs);

// What is known before calibrating: the design drawing and the tape measure.
struct ExtrinsicsPrior {
  geom::RigExtrinsics design;      // nominal rig (R_U0, n_U, R_C0 as designed)
  double lens_to_mirror_m = 0.15;  // pre-measured, fore lens to the mirror at PTU home (0, 0)
  double lens_to_mirror_sigma_m = 0.002;
};

// Residual statistics of a rig on a set of observations.
struct ResidualStats {
  int count = 0;
  double rms_px = 0.0;  // spot reprojection (laser ray cut with the board, into the camera)
  double max_px = 0.0;
  double rms_ray_distance_m = 0.0;  // 3D distance of the spot's point from the laser ray
  std::vector<double> per_observation_px;
};
ResidualStats residual_stats(const geom::RigExtrinsics& rig,
                             const std::vector<SpotObservation>& obs);

struct BaselineResult {
  geom::RigExtrinsics rig;
  ResidualStats residuals;
  int passes = 0;     // passes of steps 2-4 run
  std::string error;  // empty on success
  bool ok() const { return error.empty(); }
};

// The paper's four sub-steps (linear least squares, D_i eliminated per point). Needs >= 7 spots.
// passes = 1 is the paper's single pass; more passes repeat steps 2-4 (all linear) until the
// estimate stops moving (at most `passes`).
BaselineResult four_step_baseline(const std::vector<SpotObservation>& obs,
                                  const ExtrinsicsPrior& prior, int passes = 2000);

struct JointOptions {
  double spot_sigma_px = 0.3;  // residual scale (the detector's repeatability, paper Table 3)
  double huber_sigmas = 3.0;   // Huber loss threshold in units of spot_sigma_px
  int max_iterations = 200;
  bool compute_covariance = true;
  bool fix_mirror = false;  // hold R_U0, n_U at the initial values (the paper's assumption)
  // With board observations: estimate every board pose together with the rig (corner
  // reprojections beside the spot reprojections) instead of freezing solvePnP's plane.
  bool refine_boards = true;
  // Corner sigma (px per axis); 0: from each board's solvePnP residual (rms over the 2N - 6
  // degrees of freedom), floored at 0.02 px.
  double corner_sigma_px = 0.0;
  // With refined boards: a focal-length scale per zoom that saw a board, estimated too (the
  // board's depth from its corners is proportional to the focal length, so a 0.1 % focal error
  // is a 10 mm plane error at 10 m; the laser spots see the depth independently). Prior: the
  // intrinsics step's focal length, 1 +- focal_scale_sigma.
  bool refine_focal = true;
  double focal_scale_sigma = 0.005;
};

// One-sigma uncertainties from the covariance (tangent space for rotations: rad about L's axes).
struct ExtrinsicsUncertainty {
  bool valid = false;
  Eigen::Vector3d camera_r0_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d camera_t_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d ptu_r0_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d ptu_t_m = Eigen::Vector3d::Zero();
  Eigen::Vector2d mirror_normal_rad = Eigen::Vector2d::Zero();  // tangent of the unit sphere
  double mirror_offset_m = 0.0;
  double lens_to_mirror_m = 0.0;
  std::string error;
};

struct JointResult {
  geom::RigExtrinsics rig;
  // The board poses as the solve left them (solvePnP's when the boards were not refined), by
  // board_id order of the observations passed in; the spots' planes follow them.
  std::vector<BoardObservation> boards;
  // (zoom position, focal scale) estimated with the boards (refine_focal); 1 = as calibrated.
  std::vector<std::pair<int, double>> focal_scales;
  ResidualStats residuals;
  ExtrinsicsUncertainty uncertainty;
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  std::string solver_report;  // Ceres' brief report
  std::string error;          // empty on success
  bool ok() const { return error.empty(); }
};

// `boards`: the placements the spots lie on (may be empty: the spots' planes are then exact).
JointResult solve_joint(const std::vector<SpotObservation>& obs, const ExtrinsicsPrior& prior,
                        const geom::RigExtrinsics& initial, const JointOptions& options = {},
                        const std::vector<BoardObservation>& boards = {});

// Ceres' GradientChecker on every cost function of the joint problem, evaluated at `at` for each
// of the first `max_observations` observations (and the priors). One entry per probe.
struct GradientCheckEntry {
  // "spot_reprojection", "spot_on_board", "board_corner", "focal_scale_prior",
  // "lens_to_mirror_prior", "roll_gauge"
  std::string cost;
  bool ok = false;
  double max_relative_error = 0.0;
  std::string log;
};
std::vector<GradientCheckEntry> check_cost_gradients(
    const std::vector<SpotObservation>& obs, const ExtrinsicsPrior& prior,
    const geom::RigExtrinsics& at, int max_observations = 10, double relative_precision = 1e-6,
    const std::vector<BoardObservation>& boards = {});

// Roll of R_U0 about L's +Z relative to the design (the gauge coordinate held fixed), rad.
double ptu_roll_about_beam_rad(const geom::RigExtrinsics& rig, const geom::RigExtrinsics& design);

// `reference` turned about L's +Z so that its roll gauge matches `like` (shift along +Z is not
// removed: it is the pre-measured lens-to-mirror distance's error and is reported as such).
geom::RigExtrinsics align_gauge(const geom::RigExtrinsics& reference,
                                const geom::RigExtrinsics& like, const geom::RigExtrinsics& design);

// Parameter errors of `estimate` against `reference` after align_gauge.
struct ExtrinsicsErrors {
  double camera_r0_mrad = 0, ptu_r0_mrad = 0, mirror_normal_mrad = 0;
  double camera_t_mm = 0, ptu_t_mm = 0, mirror_offset_mm = 0, lens_to_mirror_mm = 0;
  double home_beam_direction_mrad = 0, home_virtual_source_mm = 0;  // the laser ray at PTU home
  // The same ray in the camera frame (camera and PTU at home): what triangulation depends on.
  // Free of the near-gauge of the incident beam's direction, which a small PTU range leaves weak.
  double home_beam_in_camera_mrad = 0, home_virtual_source_in_camera_mm = 0;
  double max_rotation_mrad() const;
  double max_translation_mm() const;
};
ExtrinsicsErrors compare_extrinsics(const geom::RigExtrinsics& estimate,
                                    const geom::RigExtrinsics& reference,
                                    const geom::RigExtrinsics& design);

double lens_to_mirror_at_home_m(const geom::RigExtrinsics& rig);

}  // namespace ldv::calib
