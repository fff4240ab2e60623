#pragma once
// The engine thread: typed commands in (a mutex-protected queue), immutable snapshots out
// (std::atomic<std::shared_ptr<const Snapshot>>). Each command runs as a synchronous algorithm on
// the engine thread with its own stop token, so CancelCurrent (or the engine's destruction) stops
// a running pointing or focus promptly. Every PTU move goes through the safety interlock.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stop_token>
#include <thread>

#include "ldv/control/commands.h"
#include "ldv/control/engine_audio.h"
#include "ldv/control/focus.h"
#include "ldv/control/interlock.h"
#include "ldv/control/pointing.h"
#include "ldv/control/snapshot.h"
#include "ldv/devices/device_set.h"
#include "ldv/geometry/rig_calibration.h"

namespace ldv::control {

class EngineWizard;  // engine_wizard.h: the calibration wizard's device work
struct WizardSetup;

enum class PointingMethod { paper, model };

struct EngineOptions {
  std::shared_ptr<WizardSetup> wizard;  // calibration wizard (app); null: built from calibration
  FocusStrategy focus = FocusStrategy::fast;
  PointingMethod pointing = PointingMethod::model;
  double tick_period_s = 1.0 / 15.0;  // device time between snapshots when idle
  double ptu_speed_rad_s = 0.5;
  double scene_near_m = 2.0, scene_far_m = 200.0;
  InterlockOptions interlock;
  std::size_t max_log_lines = 200;
  AudioSinkFactory audio_sink;  // where live audio plays (empty: a null sink on the clock)
  EngineAudioOptions audio;
};

// The PointingPlant of the real (or simulated) devices: PTU moves through the interlock, the spot
// found by laser on/off differencing along the epipolar segment (ldv_vision).
class DevicePlant final : public PointingPlant {
 public:
  DevicePlant(const DeviceSet& devices, const SafetyInterlock& interlock, double ptu_speed_rad_s,
              std::optional<geom::FocusLaw> focus_law = std::nullopt);
  Status move_ptu(geom::PanTilt target, std::stop_token stop) override;
  // The same, running `while_moving` (another device's commands) while the PTU travels.
  Status move_ptu(geom::PanTilt target, std::stop_token stop, const WhileMoving& while_moving);
  Result<geom::PanTilt> ptu_position() override;
  geom::PanTilt ptu_resolution() const override { return resolution_; }
  Result<Eigen::Vector2d> find_spot(const geom::EpipolarSegment& search,
                                    std::stop_token stop) override;
  // Sets the focus for that range during the next PTU move, or before the next spot search if no
  // move comes first (the focus motor and the PTU run at the same time).
  void expect_spot_at_range(double range_m) override;
  // The last laser-on frame the detector looked at.
  const cv::Mat& last_frame() const { return last_on_; }
  // A newly loaded calibration's focus law (the calibration wizard's Load).
  void set_focus_law(std::optional<geom::FocusLaw> law) { focus_law_ = law; }
  // Whether a spot search leaves the laser on (the default: the operator's pointing ends on a
  // lit spot) or off, for a caller that lights it itself once the pointing has converged, so
  // that the beam is dark during the pointing's moves and between its looks.
  void set_lit_after_search(bool lit) { lit_after_search_ = lit; }
  // Called with each laser-off frame of a spot search; when it returns false (somebody is at the
  // beam) the search stops there with the laser off and says so (out_of_range).
  void set_dark_frame_check(std::function<bool(const cv::Mat& frame_bgr)> check) {
    dark_frame_check_ = std::move(check);
  }
  // Asked before a spot search goes on past its first laser-on frame (the alternation for faint
  // far spots, up to 17 flashes); when it returns true the search ends there (the mission's beam
  // watch: the beam's path is partly outside the view, where more flashes could be on somebody).
  void set_single_flash_check(std::function<bool()> check) { single_flash_ = std::move(check); }

 private:
  DeviceSet devices_;
  const SafetyInterlock& interlock_;
  double speed_;
  geom::PanTilt resolution_;
  std::optional<geom::FocusLaw> focus_law_;
  std::optional<int> pending_focus_step_;
  PtuSpeeds speeds_;  // this plant is the PTU's only mover
  cv::Mat last_on_;
  bool lit_after_search_ = true;
  std::function<bool(const cv::Mat&)> dark_frame_check_;
  std::function<bool()> single_flash_;

  void apply_pending_focus();
  // The search itself; `lit` tells whether it left the laser on.
  Result<Eigen::Vector2d> search_spot(const geom::EpipolarSegment& search, std::stop_token stop,
                                      bool& lit);
};

class Engine {
 public:
  Engine(DeviceSet devices, geom::RigCalibration calibration, EngineOptions options = {});
  ~Engine();  // stops the thread (cancelling the running command) and joins
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  void start();
  void stop();
  // Thread-safe. CancelCurrent also stops the running command at once.
  void push(Command command);
  // The latest published snapshot (never null after construction).
  SnapshotPtr snapshot() const { return snapshot_.load(); }
  const SafetyInterlock& interlock() const { return interlock_; }
  // The calibration in use (the wizard's Load replaces it). Not while the thread runs.
  const geom::RigCalibration& calibration() const { return calib_; }

  // Runs one command synchronously on the caller's thread (tests, headless tools). Not while the
  // thread runs.
  void execute(const Command& command, std::stop_token stop = {});
  // Refreshes device states and publishes a snapshot (the thread does this every tick).
  void publish(bool grab_frame = true);

 private:
  void run(std::stop_token stop);
  void log(const std::string& level, const std::string& text);
  CameraPose camera_pose();
  void do_pick(const PickSurface& pick, std::stop_token stop);
  void do_focus(FocusStrategy strategy, std::stop_token stop);
  void do_move_ptu(geom::PanTilt target, std::stop_token stop);
  void do_seed(const SeedLaserSpot& seed, std::stop_token stop);
  void do_mission(std::stop_token stop);
  void use_calibration(const geom::RigCalibration& calibration);  // the wizard's Load
  EngineWizard& wizard();                                         // made on first use

  DeviceSet devices_;
  geom::RigCalibration calib_;
  EngineOptions o_;
  SafetyInterlock interlock_;
  DevicePlant plant_;
  FocusMemory focus_memory_;

  // Engine-thread state, copied into each snapshot.
  Snapshot state_;
  std::optional<geom::Triangulation> last_spot_;
  std::uint64_t tick_ = 0;
  // Snapshots published per second of real time (the status bar's engine rate), over >= 1 s.
  std::chrono::steady_clock::time_point rate_since_ = std::chrono::steady_clock::now();
  std::uint64_t rate_since_tick_ = 0;
  std::optional<double> last_poll_s_;   // device time of the last device-state poll (none: poll)
  std::unique_ptr<EngineAudio> audio_;  // live audio: pipeline, sink, meters, recording

  std::mutex queue_mutex_;
  std::condition_variable_any queue_cv_;
  std::deque<Command> queue_;
  std::mutex action_mutex_;
  std::stop_source action_stop_;
  std::atomic<std::shared_ptr<const Snapshot>> snapshot_;
  std::jthread thread_;
  std::unique_ptr<EngineWizard> wizard_;  // the calibration wizard (Wizard, WizardPick)
};

}  // namespace ldv::control
