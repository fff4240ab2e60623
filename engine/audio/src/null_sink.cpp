#include <algorithm>
#include <cmath>

#include "ldv/audio/sink.h"

namespace ldv::audio {

NullSink::NullSink(std::shared_ptr<Clock> clock, NullSinkConfig config)
    : clock_(std::move(clock)), config_(config) {}

void NullSink::advance() {
  if (!started_) return;
  const double t = clock_->now_s();
  const auto due =
      std::uint64_t(std::max(0.0, std::floor((t - start_time_s_) * config_.sample_rate_hz)));
  if (due <= consumed_) return;
  if (due > written_) {
    // The device ran dry: it played silence for the missing frames, and everything queued later
    // plays that much later (what a callback stream with a ring buffer does).
    ++underruns_;
    silence_ += due - written_;
    written_ = due;
  }
  consumed_ = due;
}

Status NullSink::write(std::span<const float> samples, std::stop_token stop) {
  const float g = output_gain();
  float peak = 0.0f;
  for (float s : samples) peak = std::max(peak, std::abs(s * g));
  last_peak_ = peak;
  advance();
  const auto capacity = std::uint64_t(std::llround(config_.buffer_s * config_.sample_rate_hz));
  std::size_t done = 0;
  while (done < samples.size()) {
    const std::uint64_t room =
        capacity > written_ - consumed_ ? capacity - (written_ - consumed_) : 0;
    if (room == 0) {
      // Wait until the device has consumed one more chunk (device time).
      // Half a frame beyond the boundary so that rounding in advance() cannot leave the
      // consumption one frame short (which would wait forever on a FastClock).
      const double t_next =
          start_time_s_ +
          (double(consumed_ + std::min<std::uint64_t>(samples.size() - done, capacity)) + 0.5) /
              config_.sample_rate_hz;
      if (!clock_->sleep_until(t_next, stop))
        return Status(StatusCode::cancelled, "NullSink: stopped while waiting for buffer space");
      advance();
      continue;
    }
    const std::size_t n = std::size_t(std::min<std::uint64_t>(room, samples.size() - done));
    written_ += n;
    real_written_ += n;
    done += n;
    if (!started_ && double(written_) >= config_.prefill_s * config_.sample_rate_hz) {
      started_ = true;
      start_time_s_ = clock_->now_s();
    }
  }
  return {};
}

SinkStats NullSink::stats() const {
  SinkStats s;
  s.frames_written = real_written_;
  s.frames_played = consumed_;
  s.underruns = underruns_;
  s.silence_frames = silence_;
  s.buffered_s = double(written_ - consumed_) / config_.sample_rate_hz;
  return s;
}

}  // namespace ldv::audio
