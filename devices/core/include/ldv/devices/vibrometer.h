#pragma once
// The laser Doppler vibrometer's controller (Polytec OFV-5000 + OFV-505 head): focus, the device's
// own autofocus, signal level, laser and velocity range. The velocity itself is a separate stream
// (velocity_source.h), as on the real device where it leaves through an analog output.
#include <cstdint>
#include <string>

#include "ldv/devices/status.h"

namespace ldv {

enum class AutofocusSpan { full, medium, small };
enum class AutofocusState { idle, searching, found, failed };

struct AutofocusStatus {
  AutofocusState state = AutofocusState::idle;
  double progress = 0.0;  // 0..1 while searching, where the device reports it
};

struct FocusRange {
  int min_step = 0;
  int max_step = 3300;
};

class Vibrometer {
 public:
  virtual ~Vibrometer() = default;
  virtual std::string name() const = 0;
  virtual Result<FocusRange> focus_range() = 0;
  virtual Result<int> focus_step() = 0;
  // Moves the focus motor; returns after the motor has settled.
  virtual Status set_focus_step(int step) = 0;
  // The device's own autofocus: starts a search (span around the current step, or an area), then
  // poll autofocus_status() until found/failed; focus_step() then gives the result.
  virtual Status start_autofocus(AutofocusSpan span) = 0;
  virtual Status start_autofocus_area(int min_step, int max_step) = 0;
  virtual Result<AutofocusStatus> autofocus_status() = 0;
  // Signal level of the returned light, 0..signal_level_full_scale() (the paper reads 0..512).
  virtual Result<int> signal_level() = 0;
  virtual Result<int> signal_level_full_scale() = 0;
  virtual Status set_laser(bool on) = 0;
  virtual Result<bool> laser_on() = 0;
  // Velocity decoder range in mm/s per volt of the analog output (1, 2, 10, 50).
  virtual Status set_velocity_range(double mm_s_per_v) = 0;
  virtual Result<double> velocity_range() = 0;
  // Number of commands sent to the controller so far (benchmarks count them).
  virtual std::uint64_t commands_sent() const = 0;
};

}  // namespace ldv
