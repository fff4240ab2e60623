#include "ldv/devices/clock.h"

#include <algorithm>
#include <thread>

namespace ldv {

bool FastClock::sleep_until(double t_s, std::stop_token stop) {
  if (stop.stop_requested()) return false;
  double cur = now_s_.load();
  while (cur < t_s && !now_s_.compare_exchange_weak(cur, t_s)) {
  }
  return true;
}

RealTimeClock::RealTimeClock() : start_(std::chrono::steady_clock::now()) {}

double RealTimeClock::now_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

bool RealTimeClock::sleep_until(double t_s, std::stop_token stop) {
  // Sleep in short slices so a stop request is honoured promptly.
  for (;;) {
    if (stop.stop_requested()) return false;
    const double left = t_s - now_s();
    if (left <= 0.0) return true;
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(left, 0.01)));
  }
}

std::shared_ptr<Clock> make_clock(bool fast) {
  if (fast) return std::make_shared<FastClock>();
  return std::make_shared<RealTimeClock>();
}

}  // namespace ldv
