#pragma once
// The calibration wizard as an engine-side state machine:
//   intrinsics -> extrinsics -> focus curve -> validation -> save -> done.
// Each step collects data (board views, spots on the board, (distance, best step) pairs, laser
// points on a plane), says what the operator must do next and how far it has got, and solves when
// the operator presses Next. Device I/O (moving the PTU, grabbing frames, running the spot
// detector, the autofocus) stays with the caller, which feeds the results in: the wizard itself
// never blocks, so the engine thread can run it between ticks and a UI can draw its status.
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ldv/calib/calibration_file.h"
#include "ldv/calib/extrinsics.h"
#include "ldv/calib/focus_fit.h"
#include "ldv/calib/intrinsics.h"
#include "ldv/calib/validation.h"
#include "ldv/devices/status.h"
#include "ldv/geometry/rig_calibration.h"

namespace ldv::calib {

enum class WizardStep { intrinsics, extrinsics, focus_curve, validation, save, done };
const char* to_string(WizardStep step);

struct WizardConfig {
  BoardSpec board;
  std::vector<int> zooms;  // intrinsics at these zoom positions (the issue asks for six or more)
  cv::Size image_size{640, 480};
  // One principal point for all zooms (shared_principal_point in intrinsics.h); false: each zoom
  // within 2x the widest focal length keeps its own, narrower ones take the widest's.
  bool shared_principal_point = true;
  int min_views_per_zoom = 4;
  int min_boards = 3;  // extrinsics: board placements
  int min_spots = 40;  // ... and laser spots over all of them
  int min_focus_samples = 6;
  int min_plane_points = 20;
  ExtrinsicsPrior prior;  // design rig and the pre-measured lens-to-mirror distance
  JointOptions joint;
  double ptu_resolution_rad = 0.0;  // for the error model written to the file
};

struct WizardStatus {
  WizardStep step = WizardStep::intrinsics;
  std::string step_name;
  std::string instruction;        // what the operator must do next
  double progress = 0.0;          // 0..1 within the step
  std::vector<double> residuals;  // of the last solve in this step (px, steps or mm)
  std::string last_error;
  std::string summary;  // result of the last finished step
};

class CalibrationWizard {
 public:
  explicit CalibrationWizard(WizardConfig config);

  WizardStatus status() const;
  WizardStep step() const { return step_; }
  const WizardConfig& config() const { return config_; }

  // Intrinsics: the board's corners as detected at a zoom position (detect_board).
  Status add_board_view(int zoom_position, const std::vector<cv::Point2f>& corners_px);

  // Extrinsics: a new board placement, located with the intrinsics of the first step. Returns
  // the board plane; following add_spot calls belong to it.
  Result<BoardPose> set_board(const std::vector<cv::Point2f>& corners_px, int zoom_position,
                              double cam_pan_rad, double cam_tilt_rad);
  // A laser spot detected on the current board with the PTU at the given (read-back) angles.
  Status add_spot(double ptu_pan_rad, double ptu_tilt_rad, const Eigen::Vector2d& spot_px);
  // Lower level: a complete observation (tests, replays).
  Status add_spot_observation(const SpotObservation& obs);
  // Where the design rig expects the beam on the current board for the given PTU angles (the
  // search seed for the spot detector); empty before set_board.
  std::optional<Eigen::Vector2d> predicted_spot_px(double ptu_pan_rad, double ptu_tilt_rad) const;

  // Click-to-pick: the operator's seed for the next spot detection (any step); take_seed()
  // returns and clears it.
  void pick(double x_px, double y_px);
  std::optional<Eigen::Vector2d> take_seed();

  // Focus curve: a distance measured by triangulation and the device's best focus step there.
  Status add_focus_sample(double distance_m, double best_step);

  // Validation: a laser point triangulated with the calibration so far (the plane experiment).
  Status add_plane_point(const Eigen::Vector3d& point_in_ldv);

  // Solve the current step and move on (intrinsics: calibrateCamera per zoom; extrinsics: the
  // four-step baseline, then the joint solve from it; focus: the eq. 13 fit; validation: the plane
  // fit). On error the step stays and last_error says why.
  Status next();
  Status back();
  Status save(const std::string& path, const CalibrationMetadata& metadata = {});

  const geom::RigCalibration& calibration() const { return calibration_; }
  const std::optional<BaselineResult>& baseline() const { return baseline_; }
  const std::optional<JointResult>& joint() const { return joint_; }
  const std::optional<FocusFit>& focus() const { return focus_; }
  const std::optional<PlaneFit>& plane() const { return plane_; }
  const std::vector<SpotObservation>& spots() const { return spots_; }
  // The board placements of the extrinsics step (corners and solvePnP pose).
  const std::vector<BoardObservation>& boards() const { return board_views_; }

 private:
  Status fail(Status s);
  Status wrong_step(const char* what) const;
  int views_at(int zoom) const;

  WizardConfig config_;
  WizardStep step_ = WizardStep::intrinsics;
  std::vector<std::pair<int, std::vector<cv::Point2f>>> views_;
  std::vector<ZoomCalibration> zoom_results_;
  std::optional<SpotObservation> board_;  // current placement (pose, camera, zoom)
  int boards_ = 0;
  std::vector<SpotObservation> spots_;
  std::vector<BoardObservation> board_views_;
  std::vector<FocusSample> focus_samples_;
  std::vector<Eigen::Vector3d> plane_points_;
  std::optional<Eigen::Vector2d> seed_;
  std::optional<BaselineResult> baseline_;
  std::optional<JointResult> joint_;
  std::optional<FocusFit> focus_;
  std::optional<PlaneFit> plane_;
  geom::RigCalibration calibration_;
  std::vector<double> residuals_;
  std::string last_error_, summary_;
};

}  // namespace ldv::calib
