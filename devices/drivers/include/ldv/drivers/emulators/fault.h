#pragma once
// Faults an emulator can put on its replies, to prove that the drivers recover from them.
#include <array>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <random>
#include <string>

namespace ldv::drivers {

enum class FaultKind {
  drop,        // the reply never comes
  delay,       // the reply comes late (after the driver's timeout)
  truncate,    // only the first part of the reply comes, without its terminator
  corrupt,     // one byte of the reply is replaced by a byte the grammar does not allow
  disconnect,  // TCP: the connection is closed; pty/UDP: the device is silent for a while
};
inline constexpr std::array<FaultKind, 5> kAllFaults{FaultKind::drop, FaultKind::delay,
                                                     FaultKind::truncate, FaultKind::corrupt,
                                                     FaultKind::disconnect};
const char* to_string(FaultKind kind);
std::optional<FaultKind> parse_fault(const std::string& name);

struct FaultOptions {
  double probability = 0.0;  // chance that a reply gets a random fault
  std::uint64_t seed = 1;
  double delay_s = 0.8;    // real seconds a delayed reply waits
  double silence_s = 0.6;  // real seconds a pty/UDP "disconnect" keeps the device silent
};

// Thread-safe: tests queue faults from their thread, the emulator thread takes them.
class FaultInjector {
 public:
  explicit FaultInjector(FaultOptions options = {}) : options_(options), rng_(options.seed) {}
  // The next reply gets this fault (queued faults come before random ones).
  void inject_next(FaultKind kind);
  // Called once per reply by the emulator.
  std::optional<FaultKind> next();
  std::uint64_t injected() const;
  std::uint64_t injected(FaultKind kind) const;
  const FaultOptions& options() const { return options_; }
  void set_probability(double p);

 private:
  mutable std::mutex mutex_;
  FaultOptions options_;
  std::mt19937_64 rng_;
  std::deque<FaultKind> queue_;
  std::array<std::uint64_t, 5> counts_{};
};

}  // namespace ldv::drivers
