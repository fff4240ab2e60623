#include "ldv/audio/spike_repair.h"

#include <algorithm>
#include <cmath>

namespace ldv::audio {

bool SpikeRepairConfig::is_valid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "SpikeRepairConfig: " + m;
    return false;
  };
  if (!(threshold_mad > 0.0)) return fail("threshold_mad must be > 0");
  if (max_spike_samples < 1) return fail("max_spike_samples must be >= 1");
  if (mad_window_samples < 16) return fail("mad_window_samples must be >= 16");
  if (!(min_threshold > 0.0)) return fail("min_threshold must be > 0");
  return true;
}

SpikeRepair::SpikeRepair(SpikeRepairConfig config) : config_(config) {
  reset();
}

void SpikeRepair::reset() {
  pending_.assign(config_.max_spike_samples, 0.0);
  pending_base_ = -(long long)config_.max_spike_samples;
  scan_ = 0;
  prev_good_ = 0.0;
  last_raw_ = 0.0;
  abs_diff_.assign(config_.max_spike_samples, 0.0);
  diff_base_ = pending_base_;
  chunk_ = -1;
  threshold_ = config_.min_threshold;
  stats_ = {};
}

void SpikeRepair::update_threshold(long long chunk_start) {
  // Window centred on the chunk: half behind, the rest ahead (inside the look-ahead).
  const long long half = (long long)config_.mad_window_samples / 2;
  const long long lo = std::max(diff_base_, chunk_start - half);
  const long long hi = std::min(diff_base_ + (long long)abs_diff_.size(),
                                chunk_start + (long long)config_.mad_window_samples - half);
  if (hi <= lo) return;
  scratch_.assign(abs_diff_.begin() + (lo - diff_base_), abs_diff_.begin() + (hi - diff_base_));
  auto mid = scratch_.begin() + std::ptrdiff_t(scratch_.size() / 2);
  std::nth_element(scratch_.begin(), mid, scratch_.end());
  // |d| has median = MAD when the derivative's median is ~0 (it is: velocity has no trend).
  threshold_ = std::max(config_.min_threshold, config_.threshold_mad * 1.4826 * *mid);
}

void SpikeRepair::process(std::span<const double> in, std::vector<double>& out) {
  for (double x : in) {
    abs_diff_.push_back(std::abs(x - last_raw_));
    last_raw_ = x;
    pending_.push_back(x);
  }
  const std::size_t look = config_.max_spike_samples;
  const long long chunk_len = (long long)std::max<std::size_t>(1, config_.mad_chunk_samples);
  // Examine every sample that has its full look-ahead available.
  while (scan_ + look < pending_.size()) {
    const long long abs_index = pending_base_ + (long long)scan_;
    const long long chunk =
        abs_index >= 0 ? abs_index / chunk_len : -1 - (-abs_index - 1) / chunk_len;
    if (chunk != chunk_) {
      update_threshold(chunk * chunk_len);
      chunk_ = chunk;
    }
    const double t = threshold_;
    const double x = pending_[scan_];
    if (std::abs(x - prev_good_) <= t) {
      prev_good_ = x;
      ++scan_;
      continue;
    }
    // Suspect run from scan_: a spike ends with a jump back (a second large step, of the other
    // sign) onto the trajectory it left. A sharp but genuine transient (a glottal pulse, an onset)
    // has the first step only. The tolerance grows with the run length because the true signal
    // keeps moving meanwhile.
    const double jump_in = x - prev_good_;
    std::size_t end = 0;
    for (std::size_t m = scan_ + 1; m <= scan_ + look; ++m) {
      const double tol = t * (1.0 + 0.25 * double(m - scan_));
      const double jump_back = pending_[m] - pending_[m - 1];
      if (std::abs(pending_[m] - prev_good_) <= tol && std::abs(jump_back) > 0.5 * t &&
          jump_back * jump_in < 0.0) {
        end = m;
        break;
      }
    }
    if (end == 0) {  // no return: a genuine step
      ++stats_.steps;
      prev_good_ = x;
      ++scan_;
      continue;
    }
    const double a = prev_good_, b = pending_[end];
    const double span = double(end - scan_ + 1);
    for (std::size_t m = scan_; m < end; ++m)
      pending_[m] = a + (b - a) * double(m - scan_ + 1) / span;
    ++stats_.spikes;
    stats_.samples_repaired += end - scan_;
    prev_good_ = b;
    scan_ = end + 1;
  }
  // Emit exactly in.size() samples (the oldest ones), keeping the look-ahead.
  const std::size_t emit = in.size();
  out.insert(out.end(), pending_.begin(), pending_.begin() + std::ptrdiff_t(emit));
  pending_.erase(pending_.begin(), pending_.begin() + std::ptrdiff_t(emit));
  pending_base_ += (long long)emit;
  scan_ = scan_ >= emit ? scan_ - emit : 0;
  // Keep the derivative history the next windows can reach.
  const long long keep_from = pending_base_ - (long long)config_.mad_window_samples;
  if (keep_from > diff_base_) {
    abs_diff_.erase(abs_diff_.begin(), abs_diff_.begin() + (keep_from - diff_base_));
    diff_base_ = keep_from;
  }
}

}  // namespace ldv::audio
