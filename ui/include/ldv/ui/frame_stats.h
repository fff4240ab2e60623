#pragma once
// UI frame-time statistics (median and 95th percentile over a sliding window) and the rate of new
// engine snapshots the UI actually received.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ldv::ui {

class FrameStats {
 public:
  explicit FrameStats(std::size_t window = 600) : window_(window) {}
  void add_frame_ms(double ms);
  // Counts a snapshot once per distinct engine tick; `now_s` is wall-clock seconds.
  void saw_snapshot(std::uint64_t tick, double now_s);

  double last_ms() const { return last_ms_; }
  double median_ms() const { return percentile_ms(0.5); }
  double p95_ms() const { return percentile_ms(0.95); }
  // Nearest-rank percentile over the window; 0 with no samples.
  double percentile_ms(double q) const;
  std::size_t frames() const { return total_frames_; }
  double snapshots_per_s() const;
  std::uint64_t distinct_snapshots() const { return distinct_snapshots_; }

 private:
  std::size_t window_;
  std::vector<double> ring_;
  std::size_t next_ = 0, total_frames_ = 0;
  double last_ms_ = 0;
  std::uint64_t last_tick_ = 0, distinct_snapshots_ = 0;
  bool seen_any_ = false;
  double first_s_ = 0, last_s_ = 0;
};

}  // namespace ldv::ui
