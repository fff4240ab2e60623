#pragma once
// Where the enhanced audio goes. Two back ends with the same timing contract: write() queues
// samples and waits while the playback buffer is full; the device consumes them at the sample rate;
// an underrun is counted whenever the device needed samples that had not been written yet.
//   NullSink       consumes on the shared Clock (device time), so CI without a sound card runs
//                  the same path, and a FastClock makes a 10-minute run take seconds.
//   PortAudioSink  a PortAudio output stream (portaudio_io.h).
// Volume and mute are applied as samples are queued.
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <stop_token>

#include "ldv/devices/clock.h"
#include "ldv/devices/status.h"

namespace ldv::audio {

struct SinkStats {
  std::uint64_t frames_written = 0;
  std::uint64_t frames_played = 0;   // consumed by the device (including silence after underruns)
  std::uint64_t underruns = 0;       // times the device found the buffer empty
  std::uint64_t silence_frames = 0;  // frames of silence played because of underruns
  double buffered_s = 0.0;           // queued, not yet played
};

class AudioSink {
 public:
  virtual ~AudioSink() = default;
  virtual double sample_rate_hz() const = 0;
  // Queues `samples` (mono, full scale +-1); waits while the buffer is full. Returns cancelled if
  // `stop` is requested while waiting.
  virtual Status write(std::span<const float> samples, std::stop_token stop = {}) = 0;
  virtual SinkStats stats() const = 0;

  void set_volume(double gain) { volume_.store(gain < 0.0 ? 0.0 : gain); }
  double volume() const { return volume_.load(); }
  void set_muted(bool muted) { muted_.store(muted); }
  bool muted() const { return muted_.load(); }

 protected:
  float output_gain() const { return muted_.load() ? 0.0f : float(volume_.load()); }

 private:
  std::atomic<double> volume_{1.0};
  std::atomic<bool> muted_{false};
};

struct NullSinkConfig {
  double sample_rate_hz = 48000.0;
  double buffer_s = 0.1;    // capacity of the (simulated) device buffer
  double prefill_s = 0.02;  // playback starts once this much is queued, as a real stream is primed
};

// A sink that plays nothing, on the shared clock's time.
class NullSink final : public AudioSink {
 public:
  NullSink(std::shared_ptr<Clock> clock, NullSinkConfig config = {});
  double sample_rate_hz() const override { return config_.sample_rate_hz; }
  Status write(std::span<const float> samples, std::stop_token stop = {}) override;
  SinkStats stats() const override;
  // Peak of the last written block after volume/mute (lets tests check volume and mute).
  float last_peak() const { return last_peak_; }

 private:
  void advance();  // brings the consumption up to the clock's time, counting underruns

  std::shared_ptr<Clock> clock_;
  NullSinkConfig config_;
  bool started_ = false;
  double start_time_s_ = 0.0;       // device time at which frame 0 (of played) was consumed
  std::uint64_t written_ = 0;       // frames queued in total (including silence inserted)
  std::uint64_t real_written_ = 0;  // frames the caller wrote
  std::uint64_t consumed_ = 0;
  std::uint64_t underruns_ = 0, silence_ = 0;
  float last_peak_ = 0.0f;
};

}  // namespace ldv::audio
