#pragma once
// The clock that devices and the engine share. Every delay a device has (serial round trips, motor
// travel, settling, frame periods) is spent through it, so device time is measurable and
// repeatable:
//   RealTimeClock  follows the wall clock (the GUI);
//   FastClock      jumps straight to the time waited for (tests, benchmarks, headless missions), so
//                  "focus took 0.3 s" means 0.3 s of device time whatever the host's speed.
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <stop_token>

namespace ldv {

class Clock {
 public:
  virtual ~Clock() = default;
  // Seconds of device time since the clock started.
  virtual double now_s() const = 0;
  // Blocks (real time) or jumps (fast) until now_s() >= t_s. Returns false if stopped first.
  virtual bool sleep_until(double t_s, std::stop_token stop = {}) = 0;
  bool sleep_for(double dt_s, std::stop_token stop = {}) {
    return sleep_until(now_s() + dt_s, stop);
  }
  virtual bool is_fast() const = 0;
};

class FastClock final : public Clock {
 public:
  explicit FastClock(double start_s = 0.0) : now_s_(start_s) {}
  double now_s() const override { return now_s_.load(); }
  bool sleep_until(double t_s, std::stop_token stop = {}) override;
  bool is_fast() const override { return true; }

 private:
  std::atomic<double> now_s_;
};

class RealTimeClock final : public Clock {
 public:
  RealTimeClock();
  double now_s() const override;
  bool sleep_until(double t_s, std::stop_token stop = {}) override;
  bool is_fast() const override { return false; }

 private:
  std::chrono::steady_clock::time_point start_;
};

std::shared_ptr<Clock> make_clock(bool fast);

}  // namespace ldv
