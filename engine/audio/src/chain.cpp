#include "ldv/audio/chain.h"

#include <cmath>

namespace ldv::audio {

AudioChain::AudioChain(AudioChainConfig config, std::shared_ptr<VelocitySource> source,
                       std::shared_ptr<AudioSink> sink)
    : config_(std::move(config)),
      source_(std::move(source)),
      sink_(std::move(sink)),
      pipeline_(config_.pipeline),
      meter_(config_.pipeline.output_rate_hz) {}

Result<std::unique_ptr<AudioChain>> AudioChain::create(AudioChainConfig config,
                                                       std::shared_ptr<VelocitySource> source,
                                                       std::shared_ptr<AudioSink> sink) {
  std::string error;
  if (!config.pipeline.is_valid(&error)) return Status(StatusCode::invalid_argument, error);
  if (!source) return Status(StatusCode::invalid_argument, "AudioChain: no velocity source");
  if (std::lround(source->sample_rate_hz()) != config.pipeline.input_rate_hz)
    return Status(StatusCode::invalid_argument,
                  "AudioChain: source runs at " + std::to_string(source->sample_rate_hz()) +
                      " Hz, pipeline expects " + std::to_string(config.pipeline.input_rate_hz));
  if (sink && std::lround(sink->sample_rate_hz()) != config.pipeline.output_rate_hz)
    return Status(StatusCode::invalid_argument,
                  "AudioChain: sink runs at " + std::to_string(sink->sample_rate_hz()) +
                      " Hz, pipeline outputs " + std::to_string(config.pipeline.output_rate_hz));
  if (config.block_frames == 0)
    return Status(StatusCode::invalid_argument, "AudioChain: block_frames must be > 0");
  std::unique_ptr<AudioChain> chain(new AudioChain(config, std::move(source), std::move(sink)));
  if (!config.raw_recording_path.empty()) {
    auto r = open_velocity_recording(config.raw_recording_path, config.pipeline.input_rate_hz,
                                     config.pipeline.velocity_range_mm_s_per_v);
    if (!r) return r.status();
    chain->raw_ = std::move(r.value());
  }
  if (!config.audio_recording_path.empty()) {
    auto r = open_audio_recording(config.audio_recording_path, config.pipeline.output_rate_hz);
    if (!r) return r.status();
    chain->audio_ = std::move(r.value());
  }
  return chain;
}

Status AudioChain::step(std::stop_token stop) {
  auto block = source_->read(config_.block_frames, config_.read_timeout_s);
  if (!block) {
    ++stats_.read_errors;
    return block.status();
  }
  out_.clear();
  pipeline_.process(*block, out_);
  ++stats_.blocks;
  stats_.audio_s += double(block->volts.size() + block->dropped_samples) / block->sample_rate_hz;
  if (raw_) {
    if (Status s = raw_->write(std::span<const double>(pipeline_.last_velocity_m_s())); !s.ok())
      return s;
  }
  if (audio_) {
    if (Status s = audio_->write(std::span<const float>(out_)); !s.ok()) return s;
  }
  meter_.push(out_, pipeline_.snr_estimate_db());
  if (sink_) return sink_->write(out_, stop);
  return {};
}

Status AudioChain::run(double duration_s, std::stop_token stop) {
  while (stats_.audio_s < duration_s) {
    if (stop.stop_requested()) return Status(StatusCode::cancelled, "AudioChain: stopped");
    if (Status s = step(stop); !s.ok()) return s;
  }
  return {};
}

}  // namespace ldv::audio
