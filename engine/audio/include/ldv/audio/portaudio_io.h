#pragma once
// PortAudio back ends: playback of the enhanced audio, and the real LDV's velocity arriving as a
// sound-card input (the controller's analog output into a line input) behind the same
// VelocitySource interface as the simulator. Devices are chosen by index or by a case-insensitive
// part of their name; an empty string is the host's default. The real-time callbacks only copy
// through lock-free single-producer/single-consumer rings.
#include <memory>
#include <string>
#include <vector>

#include "ldv/audio/sink.h"
#include "ldv/devices/status.h"
#include "ldv/devices/velocity_source.h"

namespace ldv::audio {

struct AudioDeviceInfo {
  int index = -1;
  std::string name;
  std::string host_api;
  int max_input_channels = 0;
  int max_output_channels = 0;
  double default_sample_rate_hz = 0.0;
};

// Every PortAudio device (empty, with an io_error status, when PortAudio cannot start).
Result<std::vector<AudioDeviceInfo>> list_audio_devices();

struct PortAudioSinkConfig {
  std::string device;  // index, part of the name, or empty for the default output
  double sample_rate_hz = 48000.0;
  int channels = 1;         // the mono signal is copied to every channel
  double buffer_s = 0.2;    // ring buffer between write() and the callback
  double prefill_s = 0.03;  // the callback starts taking samples once this much is queued
  double suggested_latency_s = 0.02;
};

class PortAudioSink final : public AudioSink {
 public:
  static Result<std::unique_ptr<PortAudioSink>> open(const PortAudioSinkConfig& config);
  ~PortAudioSink() override;
  double sample_rate_hz() const override;
  Status write(std::span<const float> samples, std::stop_token stop = {}) override;
  SinkStats stats() const override;
  std::string device_name() const;

  struct Impl;

 private:
  explicit PortAudioSink(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct PortAudioSourceConfig {
  std::string device;  // index, part of the name, or empty for the default input
  double sample_rate_hz = 48000.0;
  int channels = 1;  // channels opened
  int channel = 0;   // the one carrying the velocity signal
  // Volts at the sound card's full scale (+-1.0): depends on the input's gain; calibrate it.
  double volts_per_full_scale = 1.0;
  double buffer_s = 2.0;
};

class PortAudioVelocitySource final : public VelocitySource {
 public:
  static Result<std::unique_ptr<PortAudioVelocitySource>> open(const PortAudioSourceConfig& config);
  ~PortAudioVelocitySource() override;
  double sample_rate_hz() const override;
  Result<VelocityBlock> read(std::size_t frames, double timeout_s = 1.0) override;
  std::string device_name() const;

  struct Impl;

 private:
  explicit PortAudioVelocitySource(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace ldv::audio
