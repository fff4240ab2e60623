#include "ldv/ui/frame_stats.h"

#include <algorithm>
#include <cmath>

namespace ldv::ui {

void FrameStats::add_frame_ms(double ms) {
  last_ms_ = ms;
  ++total_frames_;
  if (ring_.size() < window_) {
    ring_.push_back(ms);
  } else {
    ring_[next_] = ms;
    next_ = (next_ + 1) % window_;
  }
}

double FrameStats::percentile_ms(double q) const {
  if (ring_.empty()) return 0.0;
  std::vector<double> sorted = ring_;
  std::sort(sorted.begin(), sorted.end());
  const double rank = std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(sorted.size()));
  const auto index = static_cast<std::size_t>(std::max(1.0, rank)) - 1;
  return sorted[std::min(index, sorted.size() - 1)];
}

void FrameStats::saw_snapshot(std::uint64_t tick, double now_s) {
  if (!seen_any_) {
    seen_any_ = true;
    first_s_ = now_s;
    last_tick_ = tick;
    distinct_snapshots_ = 1;
  } else if (tick != last_tick_) {
    last_tick_ = tick;
    ++distinct_snapshots_;
  }
  last_s_ = now_s;
}

double FrameStats::snapshots_per_s() const {
  const double span = last_s_ - first_s_;
  if (distinct_snapshots_ < 2 || span <= 0) return 0.0;
  return static_cast<double>(distinct_snapshots_ - 1) / span;
}

}  // namespace ldv::ui
