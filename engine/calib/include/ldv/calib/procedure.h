#pragma once
// The calibration as the operator runs it through the wizard, with the devices doing the work:
//   intrinsics   the camera looks at the board at each zoom (the operator moves the board between
//                views); corners detected with sub-pixel refinement; calibrateCamera per zoom.
//   extrinsics   the board at a few placements 3-8 m away; per placement the board pose (solvePnP)
//                and a grid of laser spots on it: the PTU is aimed from the current rig estimate,
//                each spot is found in a laser-on minus laser-off frame pair
//                (vision::detect_spot_difference) and kept only when it lies on the board; then
//                the four-step baseline and the joint Ceres solve from it.
//   focus curve  the operator clicks retro-reflective targets at several distances; the beam is
//                pointed at the click (triangulating the spot, re-aiming), the device's own
//                autofocus runs, and (triangulated distance, best step) is a sample for eq. 13.
//   validation   the operator clicks a grid on a flat wall (the paper's whiteboard at 6.2 m); each
//                click is pointed at and triangulated; the wizard fits the plane.
// Everything the operator does by hand (placing the board, aiming the camera, clicking) comes
// through CalibrationOperator, so the same procedure runs headless against the simulator (a
// script places the board) or with a person at the workstation. Device time is spent through the
// devices' shared clock; the procedure never reads a simulator's truth.
#include <Eigen/Core>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

#include "ldv/calib/wizard.h"
#include "ldv/devices/device_set.h"
#include "ldv/geometry/rig_calibration.h"
#include "ldv/geometry/triangulation.h"
#include "ldv/vision/spot.h"

namespace ldv::calib {

// Where the operator turned the camera (device angles) and the zoom position to use.
struct CameraAim {
  double pan_rad = 0.0, tilt_rad = 0.0;
  int zoom_position = 0;
};

// A click on a target in the image of the given camera aim.
struct TargetClick {
  CameraAim camera;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double distance_guess_m = 10.0;  // rough range (the operator's guess), to start the pointing
};

class CalibrationOperator {
 public:
  virtual ~CalibrationOperator() = default;
  // Place the board for intrinsics view `index` (of `count`) at `zoom_position` and aim the
  // camera at it. Empty: cannot.
  virtual std::optional<CameraAim> place_board_for_intrinsics(int zoom_position, int index,
                                                              int count) = 0;
  // Place the board within the laser's reach for extrinsics placement `index` (of `count`); the
  // zoom must be one of `zooms` (those with intrinsics).
  virtual std::optional<CameraAim> place_board_for_extrinsics(int index, int count,
                                                              const std::vector<int>& zooms) = 0;
  virtual void remove_board() = 0;
  // A retro-reflective target at a new distance for the focus curve (`index` of `count`).
  virtual std::optional<TargetClick> focus_target(int index, int count,
                                                  const std::vector<int>& zooms) = 0;
  // Clicks on a flat surface for the plane experiment (all with the same camera aim).
  virtual std::vector<TargetClick> plane_clicks(const std::vector<int>& zooms) = 0;
};

struct ProcedureOptions {
  WizardConfig wizard;     // zooms, board, thresholds, prior (design rig, tape measure)
  int views_per_zoom = 4;  // intrinsics views requested per zoom (retries on a missed board)
  int boards = 4;          // extrinsics board placements
  int spots_per_side = 5;  // laser spots per board: a spots_per_side^2 grid on the board
  int focus_targets = 6;   // distances for the focus curve
  double spot_search_radius_px = 120.0;  // around the predicted spot (design-rig error margin)
  vision::DifferenceSpotParams spot;
};

// One laser spot found with the laser switched on and off, the devices where they were.
struct SpotMeasurement {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double uncertainty_px = 0.0;
  double cam_pan_rad = 0.0, cam_tilt_rad = 0.0;
  int zoom_position = 0;
  double ptu_pan_rad = 0.0, ptu_tilt_rad = 0.0;  // read back
};

// A click pointed at and triangulated with a calibration.
struct PointedSpot {
  SpotMeasurement spot;
  geom::Triangulation triangulation;
  double click_error_px = 0.0;  // final distance of the spot from the click
  int iterations = 0;
  int focus_step = -1;  // where the LDV was focused for the final spot
};

struct ProcedureResult {
  Status status;  // ok, or what stopped the procedure (and in which step)
  CalibrationWizard wizard{WizardConfig{}};
  std::vector<ZoomCalibration> zooms;
  std::vector<PointedSpot> focus_points, plane_points;
  std::vector<FocusSample> focus_samples;
  int intrinsics_views_missed = 0;  // board not found
  int spots_tried = 0, spots_missed = 0, spots_off_board = 0;
  double device_time_s = 0.0;  // on the devices' clock, whole procedure
  std::vector<std::string> log;
};

// Runs every wizard step up to (not including) save. `result.wizard` is then at the save step.
ProcedureResult run_calibration(DeviceSet& devices, CalibrationOperator& op,
                                const ProcedureOptions& options, std::stop_token stop = {});

// Laser-off then laser-on frame at the current devices' pose, spot by their difference inside the
// region. Leaves the laser on.
Result<SpotMeasurement> measure_spot(DeviceSet& devices, const vision::SpotSearchRegion& region,
                                     const vision::DifferenceSpotParams& params = {});

// Inner-corner hull of a detected board (its four outer inner corners): spots inside it are
// certainly on the board.
std::vector<cv::Point2f> board_hull(const std::vector<cv::Point2f>& corners_px,
                                    const BoardSpec& board);

// Focuses the LDV for a distance with the focus law known so far (before the focus-curve step: the
// default eq. 13 coefficients, good to a few tens of steps); within 3 steps it is left alone. A
// defocused spot is large and its speckle blobs scatter its centroid by pixels, so every spot is
// measured in focus.
Status focus_for(Vibrometer& ldv, const geom::FocusLaw& law, double distance_m);

// Focuses the LDV (focus_for) for the range from the beam's home pose to the centre of a board
// at `camera_from_board`, with the rig as known so far (the design until solved).
Status focus_on_board(Vibrometer& ldv, const geom::RigCalibration& calibration,
                      const CameraAim& camera, const geom::Rigid3& camera_from_board,
                      const BoardSpec& board);

// The laser targets on a board seen in `frame_bgr` at intrinsics `k`: the centres of the dark
// squares inside the inner corners, in the camera frame, spread over at most `want` of them. A
// spot on a white square saturates the red channel and shows mostly as a grey change (the spot
// detector rightly refuses it); on a dark square it is clean and a focused spot stays inside.
std::vector<Eigen::Vector3d> dark_square_targets(const BoardSpec& board,
                                                 const geom::Rigid3& camera_from_board,
                                                 const geom::Intrinsics& k,
                                                 const cv::Mat& frame_bgr, std::size_t want);

// Moves camera and zoom, then the PTU to the given angles (waits for both to settle).
Status aim_camera(DeviceSet& devices, const CameraAim& aim);
Status move_ptu(DeviceSet& devices, double pan_rad, double tilt_rad);

// Points the beam at a clicked pixel with the given calibration: aims at the camera ray at a
// guessed range, finds the spot, re-aims at the triangulated range (refocusing the LDV there with
// the calibration's focus law), until the spot is within `tolerance_px` of the click. A first pass
// at the widest calibrated zoom keeps the spot in view when the guess is far off.
Result<PointedSpot> point_at_click(DeviceSet& devices, const geom::RigCalibration& calibration,
                                   const TargetClick& click, double tolerance_px = 1.5,
                                   const vision::DifferenceSpotParams& params = {},
                                   std::stop_token stop = {});

}  // namespace ldv::calib
