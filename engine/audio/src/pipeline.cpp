#include "ldv/audio/pipeline.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace ldv::audio {

bool PipelineConfig::is_valid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "PipelineConfig: " + m;
    return false;
  };
  if (input_rate_hz < 8000 || processing_rate_hz < 8000 || output_rate_hz < 8000)
    return fail("sample rates must be >= 8000 Hz (input " + std::to_string(input_rate_hz) +
                ", processing " + std::to_string(processing_rate_hz) + ", output " +
                std::to_string(output_rate_hz) + ")");
  if (!(velocity_range_mm_s_per_v > 0.0))
    return fail("velocity_range_mm_s_per_v must be > 0 (got " +
                std::to_string(velocity_range_mm_s_per_v) + ")");
  if (bandpass &&
      !(band_low_hz > 0.0 && band_high_hz > band_low_hz && band_high_hz < 0.5 * processing_rate_hz))
    return fail("band-pass edges must satisfy 0 < low < high < processing_rate/2");
  if (band_order < 1 || band_order > 12) return fail("band_order must be in 1..12");
  if (spike_repair && !spikes.is_valid(error)) return false;
  if (burst_repair && !bursts.is_valid(error)) return false;
  if (enhancer && !enhance.is_valid(error)) return false;
  if (agc && !agc_config.is_valid(error)) return false;
  if (!(max_gap_fill_s >= 0.0)) return fail("max_gap_fill_s must be >= 0");
  return true;
}

VoicePipeline::VoicePipeline(PipelineConfig config) : config_(std::move(config)) {
  std::string error;
  if (!config_.is_valid(&error)) throw std::invalid_argument(error);
  if (config_.spike_repair) spikes_ = std::make_unique<SpikeRepair>(config_.spikes);
  if (config_.burst_repair)
    bursts_ = std::make_unique<BurstRepair>(config_.bursts, config_.input_rate_hz);
  if (config_.input_rate_hz != config_.processing_rate_hz)
    down_ = std::make_unique<Resampler>(config_.input_rate_hz, config_.processing_rate_hz);
  if (config_.output_rate_hz != config_.processing_rate_hz)
    up_ = std::make_unique<Resampler>(config_.processing_rate_hz, config_.output_rate_hz);
  const double fs = config_.processing_rate_hz;
  if (config_.bandpass)
    band_ = butterworth_bandpass(config_.band_order, config_.band_low_hz, config_.band_high_hz, fs);
  if (config_.enhancer) enhancer_ = std::make_unique<SpeechEnhancer>(config_.enhance, fs);
  if (config_.agc) agc_ = std::make_unique<Agc>(config_.agc_config, fs);
  if (config_.limiter) limiter_ = std::make_unique<Limiter>(config_.limit, fs);
}

void VoicePipeline::process(const VelocityBlock& block, std::vector<float>& out) {
  const double scale = config_.velocity_range_mm_s_per_v / 1000.0;
  velocity_.clear();
  // Samples lost before this block: fill with silence (bounded) so time stays continuous.
  const std::size_t max_fill = std::size_t(config_.max_gap_fill_s * config_.input_rate_hz);
  const std::size_t fill = std::min(block.dropped_samples, max_fill);
  velocity_.assign(fill, 0.0);
  stats_.gap_samples_filled += fill;
  for (float v : block.volts) velocity_.push_back(double(v) * scale);
  const std::vector<double> v = velocity_;  // keep last_velocity_m_s() valid after processing
  process_velocity(v, out);
}

void VoicePipeline::process_velocity(std::span<const double> velocity_m_s,
                                     std::vector<float>& out) {
  ++stats_.blocks;
  stats_.input_samples += velocity_m_s.size();
  stage_a_.clear();
  if (spikes_) {
    spikes_->process(velocity_m_s, stage_a_);
    stats_.spikes = spikes_->stats();
  } else {
    stage_a_.assign(velocity_m_s.begin(), velocity_m_s.end());
  }
  if (bursts_) {
    stage_b_.clear();
    bursts_->process(stage_a_, stage_b_);
    stage_a_.swap(stage_b_);
    stats_.bursts = bursts_->stats();
  }
  stage_b_.clear();
  if (down_)
    down_->process(stage_a_, stage_b_);
  else
    stage_b_.swap(stage_a_);
  if (!band_.empty()) band_.process(stage_b_);
  stage_a_.clear();
  if (enhancer_)
    enhancer_->process(stage_b_, stage_a_);
  else
    stage_a_.swap(stage_b_);
  if (agc_) {
    agc_->process(stage_a_);
  } else {
    const double g = std::pow(10.0, config_.fixed_gain_db / 20.0);
    for (double& s : stage_a_) s *= g;
  }
  if (limiter_) limiter_->process(stage_a_);
  stage_b_.clear();
  if (up_)
    up_->process(stage_a_, stage_b_);
  else
    stage_b_.swap(stage_a_);
  out.reserve(out.size() + stage_b_.size());
  for (double s : stage_b_) out.push_back(float(std::clamp(s, -1.0, 1.0)));
  stats_.output_samples += stage_b_.size();
}

double VoicePipeline::latency_s() const {
  double t = 0.0;
  if (spikes_) t += double(spikes_->latency_samples()) / config_.input_rate_hz;
  if (bursts_) t += double(bursts_->latency_samples()) / config_.input_rate_hz;
  if (down_) t += down_->delay_out_samples() / config_.processing_rate_hz;
  if (!band_.empty()) {
    // Group delay at 500 Hz by finite difference of the phase.
    const double fs = config_.processing_rate_hz, f = 500.0, df = 1.0;
    const double p1 = std::arg(band_.response(f - df, fs)),
                 p2 = std::arg(band_.response(f + df, fs));
    double dp = p2 - p1;
    while (dp > std::numbers::pi) dp -= 2 * std::numbers::pi;
    while (dp < -std::numbers::pi) dp += 2 * std::numbers::pi;
    t += -dp / (2.0 * std::numbers::pi * 2.0 * df);
  }
  if (enhancer_) t += double(enhancer_->latency_samples()) / config_.processing_rate_hz;
  if (up_) t += up_->delay_out_samples() / config_.output_rate_hz;
  return t;
}

double VoicePipeline::snr_estimate_db() const {
  return enhancer_ ? enhancer_->snr_estimate_db() : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace ldv::audio
