#pragma once
// The engine's side of device faults (issue #10): every device call the mission makes goes through
// a guard that reports a failed call, retries the ones that are safe to repeat after a short pause
// of device time (a timeout, a disconnect, a garbled answer, a busy device), and says when the
// device answers again. Calls that are not safe to repeat (relative PTU moves) are reported, not
// retried; refusals (out_of_range, invalid_argument) pass straight through. Switching the laser
// off is retried harder than anything else. Outside faults the guard adds nothing: no extra
// commands, no device time.
#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "ldv/devices/device_set.h"

namespace ldv::control {

struct DeviceGuardOptions {
  int attempts = 3;               // tries of a repeatable call (laser off: 3x as many)
  double first_backoff_s = 0.05;  // device time before the first retry; doubles each retry
  double max_backoff_s = 0.5;
};

struct DeviceGuardStats {
  std::atomic<long> failures{0};  // failed calls (each attempt)
  std::atomic<long> retries{0};
  std::atomic<long> recovered{0};  // calls that failed first and then succeeded on a retry
  std::atomic<long> gave_up{0};    // calls that failed on every attempt
};

// Called with the device ("camera", "ptu", "ldv", "velocity") and what happened, e.g.
// "grab failed (timeout: ...), retrying in 0.05 s" or "answers again after 2 retries".
using DeviceFaultReport = std::function<void(const std::string& device, const std::string& text)>;

// The same devices behind the guard; `stats` (optional) counts what it did.
DeviceSet guard_devices(const DeviceSet& devices, DeviceGuardOptions options = {},
                        DeviceFaultReport report = {},
                        std::shared_ptr<DeviceGuardStats> stats = nullptr);

// A status worth retrying or restarting after (the device may come back).
bool is_transient(const Status& s);

}  // namespace ldv::control
