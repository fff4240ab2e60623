#pragma once
// Rational-ratio resampling (polyphase, Kaiser-windowed sinc). The streaming form runs block by
// block inside the pipeline with a fixed, known delay; the offline form resamples a whole signal
// and removes that delay (for the quality metrics).
#include <cstddef>
#include <span>
#include <vector>

namespace ldv::audio {

class Resampler {
 public:
  // half_taps: filter half-length in input samples of the slower side (quality vs cost);
  // cutoff_fraction: pass-band edge as a fraction of the lower Nyquist frequency.
  Resampler(int in_rate_hz, int out_rate_hz, int half_taps = 16, double cutoff_fraction = 0.9);
  int in_rate_hz() const { return in_rate_; }
  int out_rate_hz() const { return out_rate_; }
  // Appends the outputs that the new inputs complete to `out`.
  void process(std::span<const double> in, std::vector<double>& out);
  // Group delay of the filter, in output samples (a whole number: exact for this linear-phase
  // filter).
  double delay_out_samples() const;
  void reset();

 private:
  int in_rate_, out_rate_;
  int up_, down_;       // out/in = up_/down_ in lowest terms
  int taps_per_phase_;  // filter length = taps_per_phase_ * up_
  int centre_ = 0;      // filter centre in upsampled samples (a multiple of down_)
  std::vector<double> h_;
  std::vector<double> history_;  // the last taps_per_phase_ - 1 inputs, then the new block
  long long next_out_ = 0;       // index of the next output sample
  long long inputs_seen_ = 0;    // input samples received so far
};

// Whole-signal resampling with the filter delay removed: out[k] ~ in(k / out_rate).
std::vector<double> resample(std::span<const double> in, int in_rate_hz, int out_rate_hz);

}  // namespace ldv::audio
