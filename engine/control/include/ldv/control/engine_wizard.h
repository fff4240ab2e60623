#pragma once
// The calibration wizard on the engine thread (issues #6 and #8): the Wizard and WizardPick
// commands drive calib::CalibrationWizard (the non-blocking state machine) while this class does
// the device work each step needs, as calib::run_calibration does headless:
//   intrinsics   Accept: a frame at the current zoom, the board's corners, one view.
//   extrinsics   Accept: the board located (solvePnP), then the laser-spot grid on it (PTU moves
//                through the safety interlock, laser on/off spot detection), cancellable, with
//                progress in every snapshot. A WizardPick measures the spot near the click.
//   focus curve  WizardPick on a retro target: the beam pointed at the click, the device's own
//                autofocus, one (distance, best step) sample.
//   validation   WizardPicks on a flat wall: each pointed at and triangulated, one plane point.
//   Next solves the step, Back returns, Save writes the calibration file, Load makes the engine
//   use a file (a bad file leaves the old calibration and says why), Abort ends the wizard.
// The engine never reads a simulator's truth. Where the devices are simulated there are no hands
// to hold the board: the app may give an operator assist (calib::CalibrationOperator, e.g.
// calib::sim_harness::SimOperator) that places the board or aims the camera before an Accept;
// the instruction then says the simulator did it.
#include <functional>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

#include "ldv/calib/procedure.h"
#include "ldv/calib/wizard.h"
#include "ldv/control/commands.h"
#include "ldv/control/snapshot.h"
#include "ldv/devices/device_set.h"
#include "ldv/geometry/rig_calibration.h"

namespace ldv::control {

// What the app provides for the wizard (EngineOptions::wizard). Without it the engine builds a
// configuration from its current calibration (its zooms, its rig as the design, the default board).
struct WizardSetup {
  // Wizard thresholds, zooms, board, prior; and how many views / boards / spots / targets the
  // assist is asked for.
  calib::ProcedureOptions procedure;
  // The operator's hands where nobody holds the board (simulated devices); may be null.
  std::shared_ptr<calib::CalibrationOperator> assist;
  std::string assist_name = "the simulator";
  // Range guess for a click (the beam starts there and re-aims at the triangulated range).
  double click_range_guess_m = 10.0;
};

// The engine's side the wizard needs (set by Engine; the callbacks run on the engine thread).
struct EngineWizardHost {
  DeviceSet devices;
  // The engine's PTU move through the safety interlock (checked slew, straight path, blanking);
  // every PTU move of the wizard goes through it.
  std::function<Status(geom::PanTilt target, std::stop_token stop)> move_ptu;
  std::function<const geom::RigCalibration&()> calibration;  // the engine's current one
  std::function<void(const geom::RigCalibration&)> use_calibration;
  std::function<void()> publish;  // a snapshot now (progress during long device work)
  std::function<void(const std::string& level, const std::string& text)> log;
  WizardView* view = nullptr;  // the engine's snapshot state, kept up to date here
};

class EngineWizard {
 public:
  EngineWizard(EngineWizardHost host, std::shared_ptr<WizardSetup> setup);
  EngineWizard(const EngineWizard&) = delete;  // its PTU wrapper refers to host_ and stop_
  EngineWizard& operator=(const EngineWizard&) = delete;

  void execute(const Wizard& command, std::stop_token stop);
  void pick(const WizardPick& command, std::stop_token stop);

  bool active() const { return wizard_.has_value(); }
  // The state machine (tests); empty when not running.
  const calib::CalibrationWizard* wizard() const { return wizard_ ? &*wizard_ : nullptr; }

 private:
  void start();
  void accept(std::stop_token stop);
  void accept_intrinsics();
  void accept_extrinsics(std::stop_token stop);
  void accept_focus(std::stop_token stop);
  void accept_validation(std::stop_token stop);
  void next();
  void back();
  void save(const std::string& path);
  void load(const std::string& path);
  void abort();

  // One focus-curve sample or plane point from a click in the image of `camera`.
  Status focus_at(const calib::TargetClick& click, std::stop_token stop);
  Status plane_point_at(const calib::TargetClick& click, std::stop_token stop);
  // point_at_click, trying range guesses in turn until the spot is found.
  Result<calib::PointedSpot> point_at(calib::TargetClick click, double tolerance_px,
                                      std::stop_token stop);
  // The laser-spot grid on the board just located (extrinsics).
  Status spot_grid(const cv::Mat& frame, const calib::CameraAim& camera,
                   const geom::Rigid3& camera_from_board, std::stop_token stop);
  // A spot measured near `seed_px` and added when it lies on the current board.
  Status spot_near(const Eigen::Vector2d& seed_px, double radius_px);

  Result<calib::CameraAim> camera_now();
  calib::WizardConfig default_config() const;
  int next_intrinsics_zoom() const;
  void error(const std::string& text);     // last_error, the log, and the view
  void note(const std::string& text);      // the log
  void refresh();                          // host.view from the wizard
  void progress(const std::string& text);  // what the engine is doing now; publishes

  EngineWizardHost host_;
  std::shared_ptr<WizardSetup> setup_;
  DeviceSet guarded_;  // host_.devices with the PTU behind the interlock
  std::optional<calib::CalibrationWizard> wizard_;
  calib::ProcedureOptions options_;                 // of the running wizard
  std::vector<std::pair<int, int>> view_attempts_;  // zoom -> assist views tried (intrinsics)
  std::vector<std::pair<int, int>> views_added_;    // zoom -> board views added
  int boards_tried_ = 0, focus_tried_ = 0;
  bool plane_clicked_ = false;
  std::optional<std::vector<cv::Point2f>> board_hull_;        // current extrinsics board, in pixels
  Eigen::Vector2d ptu_offset_sum_ = Eigen::Vector2d::Zero();  // actual minus design angles
  int ptu_offset_n_ = 0;
  int refused_moves_ = 0;  // PTU moves of the current sweep refused (interlock or limits)
  std::optional<double> last_range_m_;  // of the last click pointed at
  std::string assist_note_;             // what the assist did last (prefixed to the instruction)
  std::string work_note_;               // what the engine is doing now (during a long Accept)
  std::stop_token stop_;                // of the running command (the PTU wrapper's moves use it)
  std::string last_error_;  // the engine's own errors (device, file); the wizard has its own
};

}  // namespace ldv::control
