#pragma once
// Sending the laser spot to a destination pixel (Section V.B, Fig. 6), two ways:
//   paper  incremental pointing: the PTU's total angles are estimated from the pixel displacement
//          (the "half the camera's angles" rule, expressed through the calibrated rig's image
//          Jacobian so the axes map correctly whatever the PTU's mounting), the PTU turns 1/m of
//          that estimate per step, the spot is found on the epipolar segment, stop under 2 px;
//   model  ours: inverse pointing (geom::point_beam_at) at the destination pixel's camera ray at an
//          assumed range, re-triangulation after each move, and a range update from the surface
//          the spot landed on. The signed error along the epipolar line says whether the beam hit
//          in front of or behind the aim point, which brackets the true range; when the spot
//          lands on another surface (a depth jump) the next range is bisected inside the bracket
//          instead of jumping between the two surfaces. PTU quantisation is handled by choosing,
//          among the neighbouring count pairs, the one the model predicts closest to the target.
//          It reports when it cannot converge (bracket collapsed, spot lost, iteration cap).
// Both are synchronous and take a stop token; the world is reached through PointingPlant.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

#include "ldv/devices/clock.h"
#include "ldv/devices/status.h"
#include "ldv/geometry/pointing.h"
#include "ldv/geometry/rig_calibration.h"
#include "ldv/geometry/triangulation.h"

namespace ldv::control {

// What pointing needs from the world. The engine's implementation moves the real/simulated PTU
// through the safety interlock and runs the vision spot detector; tests use a synthetic scene.
class PointingPlant {
 public:
  virtual ~PointingPlant() = default;
  // Moves the PTU and returns at the end of the slew (a refused move returns its status).
  virtual Status move_ptu(geom::PanTilt target, std::stop_token stop) = 0;
  virtual Result<geom::PanTilt> ptu_position() = 0;
  // One PTU count in each axis (0 when unknown).
  virtual geom::PanTilt ptu_resolution() const = 0;
  // Finds the laser spot in the current camera image, searching along `search` (the image of the
  // beam between the scene's near and far ranges); not_found-like errors when there is no spot.
  virtual Result<Eigen::Vector2d> find_spot(const geom::EpipolarSegment& search,
                                            std::stop_token stop) = 0;
  // Called before the move that should put the spot there, with the range (along the beam) where
  // it is expected to land. A badly defocused LDV beam spreads its light over a spot tens of
  // pixels wide that the camera can barely see, so the device plant sets the focus for that range
  // (one focus command; eq. 13) while the PTU travels. Synthetic plants ignore it.
  virtual void expect_spot_at_range(double range_m) { (void)range_m; }
};

struct CameraPose {
  double pan_rad = 0.0;
  double tilt_rad = 0.0;
  geom::Intrinsics intrinsics;  // at the current zoom, from calibration
};

struct PointingRequest {
  Eigen::Vector2d destination_px{0, 0};
  CameraPose camera;
  // Assumed range along the destination's camera ray: the last triangulated spot's or the target
  // region's. Empty: the geometric middle of [near_m, far_m].
  std::optional<double> range_guess_m;
  double near_m = 2.0;  // the scene's range, bounding the epipolar search and the bracket
  double far_m = 200.0;
  // Optional: a spot the caller takes as it is, short of the destination (hypothesis-and-test
  // measures a surface anywhere on it, so a spot on the target region needs no further moves).
  // Called with each triangulated spot that is not yet within tolerance; true stops there with
  // PointingOutcome::accepted set. point_model honours it; the paper's method points exactly.
  std::function<bool(const Eigen::Vector2d& spot_px, const geom::Triangulation& spot)> accept_spot;
};

struct PointingIteration {
  geom::PanTilt ptu;  // measured position after the move
  double aim_range_m = 0.0;
  std::optional<Eigen::Vector2d> spot_px;
  std::optional<double> distance_m;  // triangulated D
  double error_px = -1.0;            // |spot - destination|, -1 when no spot
};

struct PointingOutcome {
  Status status;  // ok iff converged
  bool converged = false;
  bool accepted = false;  // stopped on a spot the request's accept_spot took (status ok)
  int iterations = 0;     // PTU moves
  double final_error_px = -1.0;
  std::optional<Eigen::Vector2d> spot_px;
  std::optional<geom::Triangulation> spot;  // last triangulated spot
  geom::PanTilt ptu;
  double device_time_s = 0.0;
  std::vector<PointingIteration> history;
  std::string note;  // why it stopped
};

struct ModelPointingOptions {
  double tolerance_px = 1.0;
  // PTU moves before giving up (8 until session 12: runs on seeds 3 and 5 closing in on a
  // destination after a few lost aims were stopped a move or two short).
  int max_iterations = 10;
  int spot_retries = 1;  // re-grab when the spot is not found
};

struct PaperPointingOptions {
  double m = 20.0;  // 1/m of the estimate per step (m = 20 for a 10 m range change)
  double tolerance_px = 2.0;
  int max_iterations = 300;
};

PointingOutcome point_model(PointingPlant& plant, const geom::RigCalibration& calib, Clock& clock,
                            const PointingRequest& request,
                            const ModelPointingOptions& options = {}, std::stop_token stop = {});

PointingOutcome point_paper(PointingPlant& plant, const geom::RigCalibration& calib, Clock& clock,
                            const PointingRequest& request,
                            const PaperPointingOptions& options = {}, std::stop_token stop = {});

// The laser spot the camera should see for the given PTU angles if the beam lands at the given
// range along the destination camera ray's depth (fronto-parallel local surface). For aiming.
std::optional<Eigen::Vector2d> predict_spot_px(const geom::RigExtrinsics& rig,
                                               const CameraPose& camera, geom::PanTilt ptu,
                                               double camera_depth_m);

// Baseline |O_C - O'_L| for the given PTU angles (eq. 9's B).
double baseline_m(const geom::RigExtrinsics& rig, geom::PanTilt ptu);

}  // namespace ldv::control
