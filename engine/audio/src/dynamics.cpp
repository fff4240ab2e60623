#include "ldv/audio/dynamics.h"

#include <algorithm>
#include <cmath>

namespace ldv::audio {

bool AgcConfig::is_valid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "AgcConfig: " + m;
    return false;
  };
  if (!(target_dbfs < 0.0)) return fail("target_dbfs must be < 0");
  if (!(min_gain_db <= max_gain_db)) return fail("min_gain_db must be <= max_gain_db");
  if (!(initial_gain_db >= min_gain_db && initial_gain_db <= max_gain_db))
    return fail("initial_gain_db must be within [min_gain_db, max_gain_db]");
  if (!(rise_db_per_s > 0.0 && fall_db_per_s > 0.0)) return fail("rates must be > 0");
  if (!(chunk_s > 0.0 && chunk_s <= 0.1)) return fail("chunk_s must be in (0, 0.1] s");
  if (!(level_tau_s > 0.0)) return fail("level_tau_s must be > 0");
  return true;
}

Agc::Agc(AgcConfig config, double fs_hz)
    : config_(config),
      fs_(fs_hz),
      chunk_len_(std::max<std::size_t>(1, std::size_t(std::lround(config.chunk_s * fs_hz)))),
      gain_db_(config.initial_gain_db),
      target_gain_db_(config.initial_gain_db),
      gain_lin_(std::pow(10.0, config.initial_gain_db / 20.0)) {}

void Agc::reset() {
  *this = Agc(config_, fs_);
}

void Agc::end_chunk() {
  const double p = chunk_energy_ / double(chunk_len_);
  chunk_energy_ = 0.0;
  in_chunk_ = 0;
  // Noise floor: follows decreases at once, rises slowly (~3 dB/s), so speech does not lift it.
  if (floor_power_ <= 0.0) floor_power_ = p;
  const double rise = std::pow(10.0, 3.0 * config_.chunk_s / 10.0);
  floor_power_ = std::min(p > 0.0 ? std::max(p, 1e-300) : floor_power_, floor_power_ * rise);
  active_ = p > floor_power_ * std::pow(10.0, config_.speech_margin_db / 10.0);
  const double target_power = std::pow(10.0, config_.target_dbfs / 10.0);
  if (active_) {
    if (!seen_speech_) {
      level_power_ = p;
      seen_speech_ = true;
      // First speech: jump straight to the right gain instead of ramping for seconds.
      gain_db_ =
          std::clamp(10.0 * std::log10(target_power / p), config_.min_gain_db, config_.max_gain_db);
    } else {
      const double a = std::exp(-config_.chunk_s / config_.level_tau_s);
      level_power_ = a * level_power_ + (1.0 - a) * p;
    }
    target_gain_db_ = std::clamp(10.0 * std::log10(target_power / level_power_),
                                 config_.min_gain_db, config_.max_gain_db);
  }
  // Move towards the target at bounded rates; the per-sample ramp avoids zipper noise.
  const double diff = target_gain_db_ - gain_db_;
  const double step = std::clamp(diff, -config_.fall_db_per_s * config_.chunk_s,
                                 config_.rise_db_per_s * config_.chunk_s);
  const double next_db = gain_db_ + step;
  const double next_lin = std::pow(10.0, next_db / 20.0);
  gain_step_ = std::pow(next_lin / gain_lin_, 1.0 / double(chunk_len_));
  gain_db_ = next_db;
}

void Agc::process(std::span<double> samples) {
  for (double& s : samples) {
    chunk_energy_ += s * s;
    gain_lin_ *= gain_step_;
    s *= gain_lin_;
    if (++in_chunk_ == chunk_len_) {
      end_chunk();
      // Snap to the exact gain after the ramp (no drift from repeated multiplication).
      gain_lin_ = std::pow(10.0, gain_db_ / 20.0) / std::pow(gain_step_, double(chunk_len_));
    }
  }
}

Limiter::Limiter(LimiterConfig config, double fs_hz)
    : ceiling_(std::pow(10.0, config.ceiling_dbfs / 20.0)),
      release_coef_(std::exp(-1.0 / (std::max(1e-4, config.release_s) * fs_hz))) {}

void Limiter::process(std::span<double> samples) {
  for (double& s : samples) {
    const double a = std::abs(s);
    env_ = std::max(a, env_ * release_coef_);
    if (env_ > ceiling_) {
      s *= ceiling_ / env_;
      ++limited_;
    }
  }
}

double Limiter::gain_reduction_db() const {
  return env_ > ceiling_ ? 20.0 * std::log10(ceiling_ / env_) : 0.0;
}

}  // namespace ldv::audio
