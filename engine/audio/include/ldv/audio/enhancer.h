#pragma once
// Noise-tracking speech enhancer: short-time Fourier transform with square-root Hann windows and
// overlap-add; the noise power per bin is tracked by minimum statistics (Martin 2001: the minimum
// of the smoothed periodogram over a ~1.5 s window, bias-corrected) so it follows a changing noise
// floor without a voice detector; the gain is a decision-directed Wiener (or log-spectral
// amplitude, MMSE-LSA) rule with a floor. Streaming; delay frame - hop samples.
//
// Optional speech-presence gate across bands (presence_gate): on an LDV the FM discriminator's
// noise density rises with f, so above ~1 kHz the per-bin SNR is far below 0 dB and a per-bin
// gain cannot tell speech from noise, while 300-1500 Hz carries the voiced speech well above the
// floor. Speech energy is co-modulated across frequency (syllables and voicing switch every band
// on and off together), so the frame's SNR in the detection band is evidence for speech presence
// in the high bands too: the bins above gate_above_hz are scaled by a gate that falls from 0 dB
// (detection-band SNR >= gate_snr_high_db) to gate_depth_db (<= gate_snr_low_db), linearly in
// dB; it opens at once and closes with per-frame smoothing gate_release (the frame-level speech
// presence of OM-LSA / IMCRA, driven by the band where the speech is). Cost: unvoiced sounds
// without low-band energy (fricatives) are attenuated in the high bands with the noise.
#include <complex>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "ldv/audio/fft.h"

namespace ldv::audio {

enum class GainRule { wiener, log_mmse };

struct EnhancerConfig {
  std::size_t frame_samples = 256;  // power of two; hop = frame / 2
  double window_s = 1.5;            // minimum-statistics search window
  int subwindows = 8;               // the window is tracked in this many sub-windows
  double smoothing = 0.85;          // periodogram smoothing for the minimum search
  double dd_alpha = 0.98;           // decision-directed a-priori SNR smoothing
  double xi_min_db = -25.0;         // a-priori SNR floor
  double gain_floor_db = -18.0;     // never attenuate more than this (less musical noise)
  double noise_overestimate = 1.0;  // multiplies the tracked noise power
  GainRule rule = GainRule::log_mmse;
  bool presence_gate = false;         // see the header comment
  double gate_detect_low_hz = 300.0;  // detection band (where the speech's SNR is)
  double gate_detect_high_hz = 1500.0;
  double gate_snr_low_db = 0.0;    // detection-band SNR at which the gate is fully closed
  double gate_snr_high_db = 20.0;  // ... and fully open
  double gate_depth_db = -15.0;    // closed gate
  double gate_above_hz = 1000.0;   // bins at or above this are gated
  double gate_release = 0.5;       // per-frame smoothing while the gate closes (0: none)
  bool is_valid(std::string* error) const;
};

class SpeechEnhancer {
 public:
  SpeechEnhancer(EnhancerConfig config, double fs_hz);
  // Appends the finished output samples (whole hops; the count per call varies, the stream is
  // the input delayed by latency_samples()).
  void process(std::span<const double> in, std::vector<double>& out);
  std::size_t latency_samples() const { return frame_ - hop_; }
  std::size_t frame_samples() const { return frame_; }
  double fs_hz() const { return fs_; }
  // Per-bin noise power estimate and the last frame's noisy power (|X|^2), frame_/2+1 bins.
  const std::vector<double>& noise_power() const { return noise_; }
  const std::vector<double>& frame_power() const { return power_; }
  // Speech-to-noise estimate of the last frame over 100-4000 Hz (dB); smoothed version for meters.
  double frame_snr_db() const { return frame_snr_db_; }
  double snr_estimate_db() const { return snr_smoothed_db_; }
  double noise_bias() const { return bias_; }
  // The presence gate's value for the last frame (linear amplitude, 1 = open; 1 when disabled).
  double gate() const { return gate_; }
  void reset();

 private:
  void process_frame();
  double track_min(std::size_t k, double p);

  EnhancerConfig config_;
  double fs_;
  std::size_t frame_, hop_;
  RealFft fft_;
  std::vector<double> window_;  // sqrt periodic Hann (analysis = synthesis)
  std::vector<double> in_buf_;  // previous hop, then the hop being filled
  std::size_t in_fill_ = 0;     // new samples since the last frame
  std::vector<double> ola_;     // overlap-add accumulator (frame_)
  std::vector<double> out_ready_;
  std::vector<double> frame_buf_;
  std::vector<std::complex<double>> spec_;
  std::vector<double> power_, smoothed_, noise_, prev_gain2_power_, gain_;
  // Minimum statistics: current sub-window minimum and the minima of the last sub-windows.
  std::vector<double> sub_min_;
  std::vector<std::vector<double>> sub_mins_;
  int frames_in_sub_ = 0, sub_frames_ = 1, sub_index_ = 0, subs_filled_ = 0;
  long long frames_ = 0;
  long long tracked_frames_ = 0;  // frames that entered the minimum search (not padding)
  double bias_ = 1.0;
  double frame_snr_db_ = 0.0, snr_smoothed_db_ = 0.0;
  std::size_t band_lo_ = 1, band_hi_ = 1;
  std::size_t detect_lo_ = 1, detect_hi_ = 1, gate_from_ = 1;
  double presence_ = 0.0;  // smoothed gate opening, 0..1
  double gate_ = 1.0;
};

// Exponential integral E1(x) for x > 0 (used by the log-MMSE gain).
double expint_e1(double x);

}  // namespace ldv::audio
