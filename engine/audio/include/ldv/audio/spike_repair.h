#pragma once
// Speckle-spike detection and repair on the raw velocity, before any spectral step (NOTES section
// 5: low signal levels bring dropouts and spikes; a spike smeared by an FFT frame cannot be removed
// afterwards). A sample is suspect when its step from the last good sample exceeds k robust
// standard deviations of the recent sample-to-sample differences (median absolute deviation, MAD,
// of the derivative); the suspect run ends where the signal comes back to the trajectory it left.
// The run is replaced by a straight line. A run that does not come back within max_spike_samples
// is a genuine step (e.g. the start of a dropout) and is left alone. Streaming with a fixed delay
// of max_spike_samples (the look-ahead needed to see a spike end).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace ldv::audio {

struct SpikeRepairConfig {
  double threshold_mad = 10.0;           // k: a step > k * 1.4826 * MAD(derivative) is suspect
  std::size_t max_spike_samples = 96;    // longest run repaired (2 ms at 48 kHz); also the delay
  std::size_t mad_window_samples = 256;  // derivative window for the local MAD
  std::size_t mad_chunk_samples = 64;    // the threshold is updated this often
  double min_threshold = 1e-12;          // floor (input units) so digital silence is not "spiky"
  bool is_valid(std::string* error) const;
};

struct SpikeRepairStats {
  std::uint64_t spikes = 0;            // runs repaired
  std::uint64_t samples_repaired = 0;  // samples replaced
  std::uint64_t steps = 0;             // suspect runs left alone (did not come back)
};

class SpikeRepair {
 public:
  explicit SpikeRepair(SpikeRepairConfig config = {});
  // Emits exactly in.size() samples to `out` (appended), delayed by latency_samples().
  void process(std::span<const double> in, std::vector<double>& out);
  std::size_t latency_samples() const { return config_.max_spike_samples; }
  double threshold() const { return threshold_; }
  const SpikeRepairStats& stats() const { return stats_; }
  void reset();

 private:
  void update_threshold(long long chunk_start);

  SpikeRepairConfig config_;
  std::vector<double> pending_;  // samples not yet emitted (the look-ahead), oldest first
  std::size_t scan_ = 0;         // first index in pending_ not yet examined
  double prev_good_ = 0.0;       // last accepted (or repaired) sample before pending_[scan_]
  double last_raw_ = 0.0;
  long long pending_base_ = 0;    // absolute index of pending_[0]
  std::vector<double> abs_diff_;  // |x[n] - x[n-1]| of the raw input, from diff_base_ on
  long long diff_base_ = 0;
  long long chunk_ = -1;  // chunk whose threshold is current
  std::vector<double> scratch_;
  double threshold_ = 0.0;
  SpikeRepairStats stats_;
};

}  // namespace ldv::audio
