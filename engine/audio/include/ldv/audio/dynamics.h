#pragma once
// Gain control and limiting after the enhancer. The LDV's speech velocity spans decades with
// surface and distance (micrometres to millimetres per second), so the AGC's range is wide; it only
// adapts while speech is present (level well above its own noise-floor tracker) so pauses are not
// pumped up to full loudness. The limiter catches what the AGC is too slow for.
#include <cmath>
#include <cstddef>
#include <span>
#include <string>

namespace ldv::audio {

struct AgcConfig {
  double target_dbfs = -23.0;     // RMS level of active speech
  double initial_gain_db = 80.0;  // before any speech was seen (input in m/s)
  double min_gain_db = -40.0;
  double max_gain_db = 140.0;
  double speech_margin_db = 10.0;  // active when level > noise floor + margin
  double rise_db_per_s = 6.0;      // slow gain increase
  double fall_db_per_s = 40.0;     // faster decrease
  double level_tau_s = 0.4;        // smoothing of the active-speech level
  double chunk_s = 0.010;          // level measurement period
  bool is_valid(std::string* error) const;
};

class Agc {
 public:
  Agc(AgcConfig config, double fs_hz);
  void process(std::span<double> samples);  // in place
  double gain_db() const { return gain_db_; }
  bool speech_active() const { return active_; }
  double noise_floor_dbfs() const { return 10.0 * std::log10(floor_power_ + 1e-300); }
  void reset();

 private:
  void end_chunk();
  AgcConfig config_;
  double fs_;
  std::size_t chunk_len_;
  std::size_t in_chunk_ = 0;
  double chunk_energy_ = 0.0;
  double floor_power_ = 0.0;  // slow minimum tracker of chunk power (input units)
  double level_power_ = 0.0;  // smoothed active-speech power (input units)
  bool seen_speech_ = false, active_ = false;
  double gain_db_, target_gain_db_;
  double gain_lin_, gain_step_ = 1.0;  // per-sample multiplicative ramp within a chunk
};

struct LimiterConfig {
  double ceiling_dbfs = -1.0;
  double release_s = 0.05;
};

class Limiter {
 public:
  Limiter(LimiterConfig config, double fs_hz);
  void process(std::span<double> samples);  // in place; |out| <= ceiling
  double gain_reduction_db() const;
  std::size_t limited_samples() const { return limited_; }

 private:
  double ceiling_, release_coef_, env_ = 0.0;
  std::size_t limited_ = 0;
};

}  // namespace ldv::audio
