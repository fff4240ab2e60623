#pragma once
// The velocity-to-voice pipeline, one plain synchronous object: process(block) in, audio out; no
// threads, no I/O. Stages, in order:
//   volts -> m/s (velocity range) -> spike repair -> burst repair (input rate) -> resample to the
//   processing rate (16 kHz) -> speech band-pass -> noise-tracking enhancer -> AGC -> limiter ->
//   output rate.
// Every stage can be switched off, so the benchmark can compare raw / band-passed / enhanced audio
// through the same code. Output is full-scale float (|x| <= 1).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ldv/audio/biquad.h"
#include "ldv/audio/burst_repair.h"
#include "ldv/audio/dynamics.h"
#include "ldv/audio/enhancer.h"
#include "ldv/audio/resampler.h"
#include "ldv/audio/spike_repair.h"
#include "ldv/devices/velocity_source.h"

namespace ldv::audio {

struct PipelineConfig {
  int input_rate_hz = 48000;
  int processing_rate_hz = 16000;
  int output_rate_hz = 16000;  // 16000 or 48000 (any rate works; these are the ones tested)
  double velocity_range_mm_s_per_v = 1.0;
  bool spike_repair = true;
  bool burst_repair = true;  // speckle dropouts and smooth pulses (burst_repair.h)
  bool bandpass = true;
  bool enhancer = true;
  bool agc = true;
  bool limiter = true;
  double band_low_hz = 100.0;
  double band_high_hz = 4000.0;
  int band_order = 4;
  // Fixed gain (m/s -> full scale) used when the AGC is off.
  double fixed_gain_db = 80.0;
  SpikeRepairConfig spikes;
  BurstRepairConfig bursts;
  // Milder than EnhancerConfig's defaults: on the LDV's noise (density rising with f) a deep
  // per-bin gain floor costs intelligibility. With the speech-presence gate on (enhancer.h): the
  // bins above 1 kHz follow the frame's SNR in 300-1500 Hz. Chosen on held-out material
  // (corridor metal box, seeds 11-13, phrase_b; never the benchmark's seed 7 / phrase_a): mean
  // STOI of the enhancer alone (no AGC) 0.733 without the gate, 0.821 with it; the gate's
  // detection band was the sensitive choice (low edge 200 / 300 / 400 Hz: 0.805 / 0.821 / 0.793).
  EnhancerConfig enhance = [] {
    EnhancerConfig e;
    e.gain_floor_db = -6.0;
    e.dd_alpha = 0.95;
    e.window_s = 3.0;
    e.presence_gate = true;
    return e;
  }();
  // The talker's level over 2 s, not the syllables': with AgcConfig's 0.4 s the gain follows the
  // syllabic envelope and flattens it (held-out seeds 11-13, phrase_b: mean STOI 0.804 with 0.4 s,
  // 0.824 with 2 s, 0.819 with 1 s, 0.824 with 4 s).
  AgcConfig agc_config = [] {
    AgcConfig a;
    a.level_tau_s = 2.0;
    return a;
  }();
  LimiterConfig limit;
  // Longest gap (samples lost before a block) that is filled with silence to keep time.
  double max_gap_fill_s = 1.0;
  bool is_valid(std::string* error) const;
};

struct PipelineStats {
  std::uint64_t blocks = 0;
  std::uint64_t input_samples = 0;
  std::uint64_t output_samples = 0;
  std::uint64_t gap_samples_filled = 0;
  SpikeRepairStats spikes;
  BurstRepairStats bursts;
};

class VoicePipeline {
 public:
  // Throws std::invalid_argument with the message of PipelineConfig::is_valid on a bad config.
  explicit VoicePipeline(PipelineConfig config);
  const PipelineConfig& config() const { return config_; }

  // One block of analog-output volts in, the finished output samples appended to `out`.
  void process(const VelocityBlock& block, std::vector<float>& out);
  // Same, from velocity already in m/s at the input rate.
  void process_velocity(std::span<const double> velocity_m_s, std::vector<float>& out);

  // Changing the range between blocks (the operator switched the decoder range).
  void set_velocity_range(double mm_s_per_v) { config_.velocity_range_mm_s_per_v = mm_s_per_v; }

  // Stream delay from velocity in to audio out, in seconds (filters' nominal delays; the band-pass
  // group delay at 500 Hz is included). Block buffering is the caller's and is not counted.
  double latency_s() const;
  // Speech-to-noise estimate of the enhancer (dB), or NaN when the enhancer is off.
  double snr_estimate_db() const;
  const SpeechEnhancer* enhancer() const { return enhancer_.get(); }
  const Agc* agc() const { return agc_.get(); }
  const PipelineStats& stats() const { return stats_; }
  // The last block's velocity in m/s at the input rate (after scaling, before repair): what the
  // raw recorder stores.
  const std::vector<double>& last_velocity_m_s() const { return velocity_; }

 private:
  PipelineConfig config_;
  std::unique_ptr<SpikeRepair> spikes_;
  std::unique_ptr<BurstRepair> bursts_;
  std::unique_ptr<Resampler> down_, up_;
  BiquadCascade band_;
  std::unique_ptr<SpeechEnhancer> enhancer_;
  std::unique_ptr<Agc> agc_;
  std::unique_ptr<Limiter> limiter_;
  std::vector<double> velocity_, stage_a_, stage_b_;
  PipelineStats stats_;
};

}  // namespace ldv::audio
