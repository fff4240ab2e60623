#pragma once
// Fault injection around any DeviceSet (issue #10): wrappers over the four device interfaces that,
// following a plan of faults in device time, make calls time out, fail as disconnected, leave a
// motor stuck, corrupt or drop camera frames and cut gaps into the velocity stream. The devices
// underneath (simulated, emulated or real) are untouched; outside a fault every call is passed
// through unchanged, so a plan with no faults changes nothing, device time included.
//
// Each fault records how many calls it affected and when its device first answered normally again
// after it ended (its recovery), for benchmarks (ldv-bench faults).
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "ldv/devices/device_set.h"

namespace ldv {

enum class FaultDevice { camera, ptu, ldv, velocity };
enum class FaultKind {
  timeout,        // every call waits its timeout (device time) and returns timeout
  disconnect,     // every call fails at once as disconnected (cable pulled), until reconnected
  stuck_motor,    // PTU moves / LDV focus moves are acknowledged but nothing moves
  corrupt_frame,  // camera frames fail their check (protocol_error) or arrive with garbage rows
  missing_frame,  // the camera skips frames (the next one arrives a period later)
  audio_gap,      // velocity samples in the window are lost (zeros, counted as dropped)
};

const char* to_string(FaultDevice device);
const char* to_string(FaultKind kind);

struct FaultEvent {
  double start_s = 0;
  double duration_s = 1;
  FaultDevice device = FaultDevice::camera;
  FaultKind kind = FaultKind::timeout;
  double end_s() const { return start_s + duration_s; }
};

struct FaultRecord {
  FaultEvent event;
  int calls_affected = 0;   // device calls that met the fault (0: nothing called meanwhile)
  double recovered_s = -1;  // device time of the first normal answer after the fault ended
  bool injected() const { return calls_affected > 0; }
  bool recovered() const { return recovered_s >= 0; }
};

// Faults that can happen to a device (kinds that mean nothing for it are not drawn).
std::vector<FaultKind> fault_kinds_for(FaultDevice device);

// A random plan: faults at `per_minute` on average (Poisson) between start_s and end_s, device
// and kind drawn uniformly among the meaningful pairs, each lasting 0.2-3 s (disconnects 1-8 s).
std::vector<FaultEvent> random_fault_plan(std::uint64_t seed, double start_s, double end_s,
                                          double per_minute);

class FaultInjector {
 public:
  FaultInjector(std::shared_ptr<Clock> clock, std::vector<FaultEvent> plan);

  // The fault active on `device` now, if any (counts the call as affected); nullptr otherwise.
  // Copies are returned so the caller needs no lock.
  std::optional<FaultEvent> active(FaultDevice device);
  // A call on `device` answered normally: faults on it that have ended are recovered now.
  void answered(FaultDevice device);
  // Velocity samples lost to audio gaps so far.
  void add_lost_samples(std::uint64_t n);
  std::uint64_t lost_samples() const;

  std::vector<FaultRecord> records() const;
  Clock& clock() { return *clock_; }
  const std::shared_ptr<Clock>& clock_ptr() const { return clock_; }

 private:
  std::shared_ptr<Clock> clock_;
  mutable std::mutex mutex_;
  std::vector<FaultRecord> records_;
  std::uint64_t lost_samples_ = 0;
};

// The same devices behind fault-injecting wrappers sharing `injector` (the clock is shared too).
DeviceSet with_faults(const DeviceSet& devices, std::shared_ptr<FaultInjector> injector);

}  // namespace ldv
