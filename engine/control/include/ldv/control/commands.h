#pragma once
// UI -> engine: typed commands. A button pushes one of these onto the engine's queue; it never
// calls a device. Pixel coordinates are in the full camera image (not the view's zoom/pan).
// DRAFT CONTRACT (foundation): ldv_control owns and may extend it; keep the UI in step.
#include <string>
#include <variant>

namespace ldv::control {

struct PixelRect {
  double x0_px = 0, y0_px = 0, x1_px = 0, y1_px = 0;
};

// Manual mode.
struct PickSurface {
  double x_px, y_px;
};  // point there, focus, listen
struct SeedLaserSpot {
  double x_px, y_px;
};  // operator's seed for the spot detector
struct AddNoGoZone {
  PixelRect rect_px;
};  // never put the beam there (camera at current pose)
struct ClearNoGoZones {};
struct SetAutomatic {
  bool on;
};                        // the six-step workflow on its own
struct CancelCurrent {};  // abort the running action (pointing, focus, ...)

// Devices.
struct MovePtz {
  double pan_rad, tilt_rad;
  int zoom_position;
};
struct MovePtu {
  double pan_rad, tilt_rad;
};
enum class FocusStrategy { builtin, paper, fast };
struct Focus {
  FocusStrategy strategy;
};
struct SetFocusStep {
  int step;
};
struct SetLaser {
  bool on;
};
struct SetVelocityRange {
  double mm_s_per_v;
};

// Audio.
struct SetPlayback {
  bool muted;
  double volume;
};
struct StartRecording {
  std::string path_stem;
};  // writes <stem>_raw.wav and <stem>_audio.wav
struct StopRecording {};

// Calibration wizard (engine-side state machine).
enum class WizardAction { start, next, back, accept, save, load, abort };
struct Wizard {
  WizardAction action;
  std::string path;
};
struct WizardPick {
  double x_px, y_px;
};  // click-to-pick laser point during a step

using Command =
    std::variant<PickSurface, SeedLaserSpot, AddNoGoZone, ClearNoGoZones, SetAutomatic,
                 CancelCurrent, MovePtz, MovePtu, Focus, SetFocusStep, SetLaser, SetVelocityRange,
                 SetPlayback, StartRecording, StopRecording, Wizard, WizardPick>;

}  // namespace ldv::control
