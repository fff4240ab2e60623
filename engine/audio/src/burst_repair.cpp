#include "ldv/audio/burst_repair.h"

#include <algorithm>
#include <cmath>

namespace ldv::audio {

bool BurstRepairConfig::is_valid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "BurstRepairConfig: " + m;
    return false;
  };
  if (!(threshold > 1.0)) return fail("threshold must be > 1");
  if (!(block_s > 0.0) || !(history_s > 4.0 * block_s))
    return fail("need 0 < 4 block_s < history_s");
  if (!(max_burst_s >= block_s)) return fail("max_burst_s must be >= block_s");
  if (!(margin_before_s >= 0.0 && margin_after_s >= 0.0)) return fail("margins must be >= 0");
  if (!(band_low_hz > 0.0 && band_high_hz > band_low_hz)) return fail("band edges: 0 < low < high");
  return true;
}

BurstRepair::BurstRepair(BurstRepairConfig config, double fs_hz) : config_(config), fs_(fs_hz) {
  block_ = std::max<std::size_t>(1, std::size_t(std::lround(config_.block_s * fs_)));
  history_blocks_ =
      std::max<std::size_t>(4, std::size_t(std::lround(config_.history_s * fs_)) / block_);
  max_run_blocks_ =
      std::max<std::size_t>(1, std::size_t(std::lround(config_.max_burst_s * fs_)) / block_);
  flank_blocks_ =
      std::max<std::size_t>(1, std::size_t(std::lround(config_.flank_s * fs_)) / block_);
  before_ = std::size_t(std::lround(config_.margin_before_s * fs_));
  after_ = std::size_t(std::lround(config_.margin_after_s * fs_));
  // A run is decided when it ends (at most max_run_blocks_ + 1 blocks after it starts); the margin
  // before it must still be pending then.
  // Decided when the right flank (from 2 blocks after the run) has completed.
  delay_ = (max_run_blocks_ + flank_blocks_ + 5) * block_ + before_ + after_ + 8;
  band_ =
      butterworth_bandpass(2, config_.band_low_hz, std::min(config_.band_high_hz, 0.45 * fs_), fs_);
  reset();
}

void BurstRepair::reset() {
  band_.reset();
  pending_.assign(delay_, 0.0);
  base_ = -(long long)delay_;
  count_ = 0;
  block_energy_ = 0.0;
  in_block_ = 0;
  history_.clear();
  history_next_ = 0;
  run_start_block_ = -1;
  run_blocks_ = 0;
  queued_.clear();
  candidates_.clear();
  energies_.assign(max_run_blocks_ + 2 * flank_blocks_ + 8, 0.0);
  blocks_done_ = 0;
  stats_ = {};
}

void BurstRepair::repair(long long first, long long last) {
  first = std::max(first, base_);
  last = std::min(last, base_ + (long long)pending_.size() - 1);
  if (last < first) return;
  // Straight line between the means of 4 good samples on each side.
  auto mean_at = [&](long long from, long long to) {
    double s = 0.0;
    int n = 0;
    for (long long i = std::max(from, base_);
         i <= std::min(to, base_ + (long long)pending_.size() - 1); ++i) {
      s += pending_[std::size_t(i - base_)];
      ++n;
    }
    return n > 0 ? s / n : 0.0;
  };
  const double a = mean_at(first - 4, first - 1), b = mean_at(last + 1, last + 4);
  const double span = double(last - first + 2);
  for (long long i = first; i <= last; ++i)
    pending_[std::size_t(i - base_)] = a + (b - a) * double(i - first + 1) / span;
  ++stats_.bursts;
  stats_.samples_repaired += std::uint64_t(last - first + 1);
}

double BurstRepair::max_energy(long long first_block, long long last_block) const {
  double m = 0.0;
  const long long n = (long long)energies_.size();
  for (long long j = std::max(first_block, std::max(0LL, blocks_done_ - n)); j <= last_block; ++j)
    if (j < blocks_done_) m = std::max(m, energies_[std::size_t(j % n)]);
  return m;
}

void BurstRepair::decide_candidates() {
  while (!candidates_.empty()) {
    const Candidate& c = candidates_.front();
    const long long end = c.start_block + c.blocks;  // first block after the run
    const long long right_last = end + 1 + (long long)flank_blocks_;
    if (blocks_done_ <= right_last) return;  // right flank not complete yet
    const double left = max_energy(c.start_block - 2 - (long long)flank_blocks_, c.start_block - 3);
    const double right = max_energy(end + 2, right_last);
    if (c.mean_energy > config_.isolation * std::max(left, right)) {
      queued_.emplace_back(c.start_block * (long long)block_ - (long long)before_,
                           end * (long long)block_ - 1 + (long long)after_);
    } else {
      ++stats_.not_isolated;
    }
    candidates_.erase(candidates_.begin());
  }
}

void BurstRepair::end_block(double energy) {
  const long long block_index = blocks_done_;  // the block just completed
  energies_[std::size_t(block_index % (long long)energies_.size())] = energy;
  ++blocks_done_;
  double reference = 0.0;
  const bool ready = history_.size() >= history_blocks_ / 2;
  if (ready) {
    scratch_ = history_;
    auto mid = scratch_.begin() + std::ptrdiff_t(scratch_.size() / 2);
    std::nth_element(scratch_.begin(), mid, scratch_.end());
    reference = *mid;
  }
  const bool loud = ready && energy > config_.threshold * reference;
  if (loud) {
    if (run_start_block_ < 0) {
      run_start_block_ = block_index;
      run_energy_ = 0.0;
    }
    ++run_blocks_;
    run_energy_ += energy;
  } else if (run_start_block_ >= 0) {
    if ((std::size_t)run_blocks_ <= max_run_blocks_) {
      candidates_.push_back({run_start_block_, run_blocks_, run_energy_ / double(run_blocks_)});
    } else {
      ++stats_.long_runs;
    }
    run_start_block_ = -1;
    run_blocks_ = 0;
  }
  decide_candidates();
  if (loud) return;  // loud blocks stay out of the history
  if (history_.size() < history_blocks_) {
    history_.push_back(energy);
  } else {
    history_[history_next_] = energy;
    history_next_ = (history_next_ + 1) % history_blocks_;
  }
}

void BurstRepair::process(std::span<const double> in, std::vector<double>& out) {
  for (double x : in) {
    pending_.push_back(x);
    const double y = band_.process(x);
    block_energy_ += y * y;
    ++count_;
    if (++in_block_ == block_) {
      end_block(block_energy_);
      block_energy_ = 0.0;
      in_block_ = 0;
    }
    // Repairs wait until the good samples after them (margin and line end) have arrived.
    while (!queued_.empty() && count_ > queued_.front().second + 4) {
      repair(queued_.front().first, queued_.front().second);
      queued_.erase(queued_.begin());
    }
  }
  const std::size_t emit = in.size();
  out.insert(out.end(), pending_.begin(), pending_.begin() + std::ptrdiff_t(emit));
  pending_.erase(pending_.begin(), pending_.begin() + std::ptrdiff_t(emit));
  base_ += (long long)emit;
}

}  // namespace ldv::audio
