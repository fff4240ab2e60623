#include "ldv/audio/portaudio_io.h"

#include <portaudio.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <thread>

namespace ldv::audio {
namespace {

// Pa_Initialize / Pa_Terminate are reference counted by PortAudio itself; one guard per user.
class PaSession {
 public:
  PaSession() : err_(Pa_Initialize()) {}
  ~PaSession() {
    if (err_ == paNoError) Pa_Terminate();
  }
  PaSession(const PaSession&) = delete;
  PaSession& operator=(const PaSession&) = delete;
  bool ok() const { return err_ == paNoError; }
  std::string error() const { return Pa_GetErrorText(err_); }

 private:
  PaError err_;
};

// Lock-free single-producer single-consumer ring of floats.
class Ring {
 public:
  explicit Ring(std::size_t capacity) : buf_(capacity + 1) {}
  std::size_t size() const {
    const std::size_t w = w_.load(std::memory_order_acquire),
                      r = r_.load(std::memory_order_acquire);
    return (w + buf_.size() - r) % buf_.size();
  }
  std::size_t room() const { return buf_.size() - 1 - size(); }
  std::size_t push(const float* data, std::size_t n, float gain) {
    std::size_t w = w_.load(std::memory_order_relaxed);
    const std::size_t r = r_.load(std::memory_order_acquire);
    const std::size_t free = (r + buf_.size() - w - 1) % buf_.size();
    n = std::min(n, free);
    for (std::size_t i = 0; i < n; ++i) {
      buf_[w] = data[i] * gain;
      w = (w + 1) % buf_.size();
    }
    w_.store(w, std::memory_order_release);
    return n;
  }
  std::size_t pop(float* data, std::size_t n) {
    std::size_t r = r_.load(std::memory_order_relaxed);
    const std::size_t w = w_.load(std::memory_order_acquire);
    const std::size_t avail = (w + buf_.size() - r) % buf_.size();
    n = std::min(n, avail);
    for (std::size_t i = 0; i < n; ++i) {
      data[i] = buf_[r];
      r = (r + 1) % buf_.size();
    }
    r_.store(r, std::memory_order_release);
    return n;
  }

 private:
  std::vector<float> buf_;
  std::atomic<std::size_t> w_{0}, r_{0};
};

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower((unsigned char)c));
  return s;
}

// Resolves a device spec (index, part of the name, empty = default) for input or output.
Result<PaDeviceIndex> find_device(const std::string& spec, bool output) {
  const int count = Pa_GetDeviceCount();
  if (count < 0)
    return Status(StatusCode::io_error,
                  std::string("PortAudio: cannot enumerate devices: ") + Pa_GetErrorText(count));
  auto usable = [&](PaDeviceIndex i) {
    const PaDeviceInfo* info = Pa_GetDeviceInfo(i);
    return info && (output ? info->maxOutputChannels : info->maxInputChannels) > 0;
  };
  const char* what = output ? "output" : "input";
  if (spec.empty()) {
    const PaDeviceIndex d = output ? Pa_GetDefaultOutputDevice() : Pa_GetDefaultInputDevice();
    if (d == paNoDevice)
      return Status(StatusCode::disconnected,
                    std::string("PortAudio: no default ") + what + " device (no sound card?)");
    return d;
  }
  if (std::all_of(spec.begin(), spec.end(),
                  [](char c) { return std::isdigit((unsigned char)c); })) {
    const int i = std::stoi(spec);
    if (i >= count || !usable(i))
      return Status(StatusCode::invalid_argument, "PortAudio: device index " + spec +
                                                      " is not an " + what + " device (" +
                                                      std::to_string(count) + " devices)");
    return PaDeviceIndex(i);
  }
  for (PaDeviceIndex i = 0; i < count; ++i)
    if (usable(i) && lower(Pa_GetDeviceInfo(i)->name).find(lower(spec)) != std::string::npos)
      return i;
  return Status(StatusCode::invalid_argument, "PortAudio: no " + std::string(what) +
                                                  " device whose name contains '" + spec + "'");
}

}  // namespace

Result<std::vector<AudioDeviceInfo>> list_audio_devices() {
  PaSession pa;
  if (!pa.ok()) return Status(StatusCode::io_error, "PortAudio: " + pa.error());
  std::vector<AudioDeviceInfo> out;
  const int count = Pa_GetDeviceCount();
  for (int i = 0; i < count; ++i) {
    const PaDeviceInfo* d = Pa_GetDeviceInfo(i);
    if (!d) continue;
    const PaHostApiInfo* h = Pa_GetHostApiInfo(d->hostApi);
    out.push_back({i, d->name ? d->name : "", h && h->name ? h->name : "", d->maxInputChannels,
                   d->maxOutputChannels, d->defaultSampleRate});
  }
  return out;
}

// ---- playback ---------------------------------------------------------------------------------

struct PortAudioSink::Impl {
  PaSession pa;
  PaStream* stream = nullptr;
  PortAudioSinkConfig config;
  std::string name;
  Ring ring;
  std::atomic<bool> started{false};
  std::atomic<std::uint64_t> written{0}, played{0}, underruns{0}, silence{0};
  std::vector<float> mono;

  explicit Impl(const PortAudioSinkConfig& c)
      : config(c), ring(std::size_t(std::ceil(c.buffer_s * c.sample_rate_hz))) {}

  static int callback(const void*, void* output, unsigned long frames,
                      const PaStreamCallbackTimeInfo*, PaStreamCallbackFlags, void* user) {
    auto* self = static_cast<Impl*>(user);
    auto* out = static_cast<float*>(output);
    const int ch = self->config.channels;
    if (!self->started.load(std::memory_order_relaxed) &&
        double(self->ring.size()) >= self->config.prefill_s * self->config.sample_rate_hz)
      self->started.store(true);
    std::size_t got = 0;
    if (self->started.load(std::memory_order_relaxed)) {
      // Pop into the interleaved buffer's tail, then spread to channels (in place, from the end).
      float* tmp = out + (frames * std::size_t(ch) - frames);
      got = self->ring.pop(tmp, frames);
      for (std::size_t i = 0; i < got; ++i) {
        const float v = tmp[i];
        for (int c = 0; c < ch; ++c) out[i * std::size_t(ch) + std::size_t(c)] = v;
      }
      if (got < frames) {
        self->underruns.fetch_add(1, std::memory_order_relaxed);
        self->silence.fetch_add(frames - got, std::memory_order_relaxed);
      }
      self->played.fetch_add(frames, std::memory_order_relaxed);
    }
    std::fill(out + got * std::size_t(ch), out + frames * std::size_t(ch), 0.0f);
    return paContinue;
  }
};

PortAudioSink::PortAudioSink(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

PortAudioSink::~PortAudioSink() {
  if (impl_ && impl_->stream) {
    Pa_StopStream(impl_->stream);
    Pa_CloseStream(impl_->stream);
  }
}

Result<std::unique_ptr<PortAudioSink>> PortAudioSink::open(const PortAudioSinkConfig& config) {
  if (!(config.sample_rate_hz > 0.0) || config.channels < 1 || !(config.buffer_s > 0.0))
    return Status(StatusCode::invalid_argument,
                  "PortAudioSink: sample rate, channels and buffer must be positive");
  auto impl = std::make_unique<Impl>(config);
  if (!impl->pa.ok()) return Status(StatusCode::io_error, "PortAudio: " + impl->pa.error());
  auto dev = find_device(config.device, true);
  if (!dev) return dev.status();
  const PaDeviceInfo* info = Pa_GetDeviceInfo(*dev);
  impl->name = info->name;
  PaStreamParameters p{};
  p.device = *dev;
  p.channelCount = config.channels;
  p.sampleFormat = paFloat32;
  p.suggestedLatency = std::max(config.suggested_latency_s, info->defaultLowOutputLatency);
  PaError err = Pa_OpenStream(&impl->stream, nullptr, &p, config.sample_rate_hz,
                              paFramesPerBufferUnspecified, paNoFlag, &Impl::callback, impl.get());
  if (err != paNoError)
    return Status(StatusCode::device_error, "PortAudio: cannot open output '" + impl->name +
                                                "' at " + std::to_string(config.sample_rate_hz) +
                                                " Hz: " + Pa_GetErrorText(err));
  err = Pa_StartStream(impl->stream);
  if (err != paNoError) {
    Pa_CloseStream(impl->stream);
    impl->stream = nullptr;
    return Status(StatusCode::device_error,
                  "PortAudio: cannot start output '" + impl->name + "': " + Pa_GetErrorText(err));
  }
  return std::unique_ptr<PortAudioSink>(new PortAudioSink(std::move(impl)));
}

double PortAudioSink::sample_rate_hz() const {
  return impl_->config.sample_rate_hz;
}

std::string PortAudioSink::device_name() const {
  return impl_->name;
}

Status PortAudioSink::write(std::span<const float> samples, std::stop_token stop) {
  const float g = output_gain();
  std::size_t done = 0;
  while (done < samples.size()) {
    const std::size_t n = impl_->ring.push(samples.data() + done, samples.size() - done, g);
    done += n;
    impl_->written.fetch_add(n);
    if (done < samples.size()) {
      if (stop.stop_requested())
        return Status(StatusCode::cancelled, "PortAudioSink: stopped while waiting for space");
      if (Pa_IsStreamActive(impl_->stream) != 1)
        return Status(StatusCode::disconnected,
                      "PortAudioSink: stream '" + impl_->name + "' is no longer running");
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  return {};
}

SinkStats PortAudioSink::stats() const {
  SinkStats s;
  s.frames_written = impl_->written.load();
  s.frames_played = impl_->played.load();
  s.underruns = impl_->underruns.load();
  s.silence_frames = impl_->silence.load();
  s.buffered_s = double(impl_->ring.size()) / impl_->config.sample_rate_hz;
  return s;
}

// ---- velocity input ---------------------------------------------------------------------------

struct PortAudioVelocitySource::Impl {
  PaSession pa;
  PaStream* stream = nullptr;
  PortAudioSourceConfig config;
  std::string name;
  Ring ring;
  std::atomic<std::uint64_t> dropped{0};
  std::uint64_t frames_read = 0;
  std::vector<float> scratch;

  explicit Impl(const PortAudioSourceConfig& c)
      : config(c), ring(std::size_t(std::ceil(c.buffer_s * c.sample_rate_hz))) {}

  static int callback(const void* input, void*, unsigned long frames,
                      const PaStreamCallbackTimeInfo*, PaStreamCallbackFlags, void* user) {
    auto* self = static_cast<Impl*>(user);
    if (!input) return paContinue;
    const auto* in = static_cast<const float*>(input);
    const int ch = self->config.channels, sel = self->config.channel;
    const float scale = float(self->config.volts_per_full_scale);
    float tmp[256];
    unsigned long i = 0;
    while (i < frames) {
      const unsigned long n = std::min<unsigned long>(256, frames - i);
      for (unsigned long k = 0; k < n; ++k)
        tmp[k] = in[(i + k) * std::size_t(ch) + std::size_t(sel)];
      const std::size_t pushed = self->ring.push(tmp, n, scale);
      if (pushed < n) self->dropped.fetch_add(n - pushed, std::memory_order_relaxed);
      i += n;
    }
    return paContinue;
  }
};

PortAudioVelocitySource::PortAudioVelocitySource(std::unique_ptr<Impl> impl)
    : impl_(std::move(impl)) {}

PortAudioVelocitySource::~PortAudioVelocitySource() {
  if (impl_ && impl_->stream) {
    Pa_StopStream(impl_->stream);
    Pa_CloseStream(impl_->stream);
  }
}

Result<std::unique_ptr<PortAudioVelocitySource>> PortAudioVelocitySource::open(
    const PortAudioSourceConfig& config) {
  if (!(config.sample_rate_hz > 0.0) || config.channels < 1 || config.channel < 0 ||
      config.channel >= config.channels || !(config.volts_per_full_scale > 0.0))
    return Status(StatusCode::invalid_argument,
                  "PortAudioVelocitySource: need rate > 0, 0 <= channel < channels, volts > 0");
  auto impl = std::make_unique<Impl>(config);
  if (!impl->pa.ok()) return Status(StatusCode::io_error, "PortAudio: " + impl->pa.error());
  auto dev = find_device(config.device, false);
  if (!dev) return dev.status();
  const PaDeviceInfo* info = Pa_GetDeviceInfo(*dev);
  impl->name = info->name;
  PaStreamParameters p{};
  p.device = *dev;
  p.channelCount = config.channels;
  p.sampleFormat = paFloat32;
  p.suggestedLatency = info->defaultLowInputLatency;
  PaError err = Pa_OpenStream(&impl->stream, &p, nullptr, config.sample_rate_hz,
                              paFramesPerBufferUnspecified, paNoFlag, &Impl::callback, impl.get());
  if (err != paNoError)
    return Status(StatusCode::device_error, "PortAudio: cannot open input '" + impl->name +
                                                "' at " + std::to_string(config.sample_rate_hz) +
                                                " Hz: " + Pa_GetErrorText(err));
  err = Pa_StartStream(impl->stream);
  if (err != paNoError) {
    Pa_CloseStream(impl->stream);
    impl->stream = nullptr;
    return Status(StatusCode::device_error,
                  "PortAudio: cannot start input '" + impl->name + "': " + Pa_GetErrorText(err));
  }
  return std::unique_ptr<PortAudioVelocitySource>(new PortAudioVelocitySource(std::move(impl)));
}

double PortAudioVelocitySource::sample_rate_hz() const {
  return impl_->config.sample_rate_hz;
}

std::string PortAudioVelocitySource::device_name() const {
  return impl_->name;
}

Result<VelocityBlock> PortAudioVelocitySource::read(std::size_t frames, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (impl_->ring.size() < frames) {
    if (Pa_IsStreamActive(impl_->stream) != 1)
      return Status(StatusCode::disconnected,
                    "PortAudio input '" + impl_->name + "' is no longer running");
    if (std::chrono::steady_clock::now() > deadline)
      return Status(StatusCode::timeout,
                    "PortAudio input '" + impl_->name + "': " + std::to_string(frames) +
                        " frames not there within " + std::to_string(timeout_s) + " s");
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  VelocityBlock b;
  b.sample_rate_hz = impl_->config.sample_rate_hz;
  b.dropped_samples = std::size_t(impl_->dropped.exchange(0));
  impl_->frames_read += b.dropped_samples;
  b.start_time_s = double(impl_->frames_read) / b.sample_rate_hz;
  b.volts.resize(frames);
  impl_->ring.pop(b.volts.data(), frames);
  impl_->frames_read += frames;
  return b;
}

}  // namespace ldv::audio
