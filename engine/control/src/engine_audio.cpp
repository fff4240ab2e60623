#include "ldv/control/engine_audio.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <type_traits>
#include <variant>
#include <vector>

#if __has_include("ldv/audio/pipeline.h")
#include "ldv/audio/meter.h"
#include "ldv/audio/pipeline.h"
#include "ldv/audio/recorder.h"
#include "ldv/audio/sink.h"
#define LDV_CONTROL_HAS_AUDIO 1
#endif

namespace ldv::control {

#ifdef LDV_CONTROL_HAS_AUDIO

AudioSinkChoice make_null_audio_sink(const std::shared_ptr<Clock>& clock,
                                     const std::string& status) {
  AudioSinkChoice c;
  if (!clock) {
    c.status = "no clock: no audio sink";
    return c;
  }
  audio::NullSinkConfig nc;
  nc.sample_rate_hz = 48000.0;
  nc.buffer_s = 0.25;  // above EngineAudioOptions::max_queued_s, so a write never waits
  c.sink = std::make_shared<audio::NullSink>(clock, nc);
  c.status = status;
  return c;
}

struct EngineAudio::Impl {
  std::unique_ptr<audio::VoicePipeline> pipeline;
  std::unique_ptr<audio::LiveMeter> meter;
  std::unique_ptr<audio::WavRecorder> raw, enhanced;
  std::vector<float> out;
  std::vector<float> recent;  // the last waveform_s of enhanced audio
  // Long-term (2 s) per-bin power of the enhancer's input frames, for the quality estimate.
  std::vector<double> long_term_power;
  double quality = 0.0;
};

namespace {

// The live intelligibility estimate. The audio layer has no reference-free estimate (STOI,
// segmental SNR and LSD in quality.h all need the clean speech), so this is a band-audibility
// index in the manner of the Speech Intelligibility Index (ANSI S3.5): per bin of 300-3400 Hz the
// long-term (2 s) speech-to-noise ratio from the enhancer's own noise tracker, mapped linearly from
// -15 dB (0) to +15 dB (1), averaged with equal band importance. It is an SNR-derived indicator
// (noise alone reads near 0), not a calibrated STOI prediction.
double band_audibility(const audio::SpeechEnhancer& e, std::vector<double>& long_term,
                       double block_s) {
  const auto& p = e.frame_power();
  const auto& n = e.noise_power();
  if (p.empty() || n.size() != p.size()) return 0.0;
  if (long_term.size() != p.size()) long_term.assign(p.begin(), p.end());
  const double a = 1.0 - std::exp(-block_s / 2.0);
  const double bin_hz = e.fs_hz() / double(2 * (p.size() - 1));
  double sum = 0.0;
  int bins = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    long_term[k] += a * (p[k] - long_term[k]);
    const double f = double(k) * bin_hz;
    if (f < 300.0 || f > 3400.0 || !(n[k] > 0.0)) continue;
    const double excess = std::max(long_term[k] - n[k], 1e-30 * n[k]);
    const double snr_db = 10.0 * std::log10(excess / n[k]);
    sum += std::clamp((snr_db + 15.0) / 30.0, 0.0, 1.0);
    ++bins;
  }
  return bins > 0 ? sum / bins : 0.0;
}

}  // namespace

EngineAudio::EngineAudio(DeviceSet devices, const AudioSinkFactory& factory, LogFn log,
                         EngineAudioOptions options)
    : devices_(std::move(devices)), log_(std::move(log)), o_(options), impl_(new Impl) {
  AudioSinkChoice c = factory ? factory(devices_.clock) : make_null_audio_sink(devices_.clock);
  sink_ = std::move(c.sink);
  sink_status_ = sink_ ? c.status : (c.status.empty() ? "no audio sink" : c.status);
  if (!devices_.velocity) sink_status_ = "no velocity source; " + sink_status_;
}

EngineAudio::~EngineAudio() {
  if (impl_ && (impl_->raw || impl_->enhanced)) {
    AudioView v;
    stop_recording(v, "engine closed");
  }
}

namespace {
bool ensure_pipeline(EngineAudio::Impl& m, const DeviceSet& d,
                     const std::shared_ptr<audio::AudioSink>& sink, double input_rate_hz,
                     std::string* error) {
  const int in_rate = int(std::lround(input_rate_hz));
  if (m.pipeline && m.pipeline->config().input_rate_hz == in_rate) return true;
  audio::PipelineConfig pc;
  pc.input_rate_hz = in_rate;
  pc.output_rate_hz = sink ? int(std::lround(sink->sample_rate_hz())) : 16000;
  if (d.ldv)
    if (auto r = d.ldv->velocity_range(); r && *r > 0.0) pc.velocity_range_mm_s_per_v = *r;
  std::string why;
  if (!pc.is_valid(&why)) {
    if (error) *error = "audio pipeline: " + why;
    return false;
  }
  m.pipeline = std::make_unique<audio::VoicePipeline>(pc);
  m.meter = std::make_unique<audio::LiveMeter>(double(pc.output_rate_hz), 1024, 256);
  m.recent.clear();
  m.long_term_power.clear();
  return true;
}
}  // namespace

void EngineAudio::on_block(const VelocityBlock& block, AudioView& view, DeviceStates& devices) {
  Impl& m = *impl_;
  std::string error;
  if (!ensure_pipeline(m, devices_, sink_, block.sample_rate_hz, &error)) {
    devices.audio_status = error;
    return;
  }
  ++blocks_;
  m.out.clear();
  m.pipeline->process(block, m.out);
  const int out_rate = m.pipeline->config().output_rate_hz;

  // Recording first: what is recorded does not depend on the sink keeping up. The enhanced file
  // holds the pipeline's output before volume and mute (those are the operator's listening
  // settings, not the signal).
  if (m.raw) {
    const auto& v = m.pipeline->last_velocity_m_s();
    Status s = m.raw->write(std::span<const double>(v));
    if (s.ok() && m.enhanced) s = m.enhanced->write(std::span<const float>(m.out));
    if (!s.ok()) {
      log_("error", "recording: " + s.to_string() + "; recording stopped");
      stop_recording(view, "write failed");
      devices.audio_status = "recording failed: " + s.to_string();
    }
  }

  // Playback without waiting: an empty write lets the sink bring its consumption up to date
  // (NullSink counts in device time), then only what fits below max_queued_s is queued.
  if (sink_ && !m.out.empty()) {
    (void)sink_->write(std::span<const float>{});
    const double rate = sink_->sample_rate_hz();
    const double room_s = o_.max_queued_s - sink_->stats().buffered_s;
    const auto room = std::size_t(std::max(0.0, std::floor(room_s * rate)));
    const std::size_t n = std::min(room, m.out.size());
    if (n > 0) {
      if (Status s = sink_->write(std::span<const float>(m.out.data(), n)); !s.ok())
        devices.audio_status = "playback: " + s.to_string();
    }
    dropped_frames_ += m.out.size() - n;
  }

  // Meters.
  m.meter->push(m.out, m.pipeline->snr_estimate_db());
  const audio::LiveMeasurements& lm = m.meter->latest();
  view.level_dbfs = lm.level_dbfs;
  view.snr_db = lm.snr_estimate_db;
  const std::size_t bins =
      lm.bin_hz > 0.0
          ? std::min(lm.spectrum_db.size(), std::size_t(o_.spectrum_max_hz / lm.bin_hz) + 1)
          : 0;
  view.spectrum_db.assign(lm.spectrum_db.begin(), lm.spectrum_db.begin() + std::ptrdiff_t(bins));
  view.spectrum_max_hz = bins > 0 ? double(bins - 1) * lm.bin_hz : o_.spectrum_max_hz;

  // Waveform: the last waveform_s, reduced to waveform_points (the sample of largest magnitude in
  // each bucket, so peaks survive the reduction).
  const auto keep = std::size_t(std::lround(o_.waveform_s * out_rate));
  m.recent.insert(m.recent.end(), m.out.begin(), m.out.end());
  if (m.recent.size() > keep)
    m.recent.erase(m.recent.begin(), m.recent.end() - std::ptrdiff_t(keep));
  const std::size_t points = std::min(o_.waveform_points, m.recent.size());
  view.waveform.assign(points, 0.0f);
  for (std::size_t i = 0; i < points; ++i) {
    const std::size_t a = i * m.recent.size() / points, b = (i + 1) * m.recent.size() / points;
    float best = 0.0f;
    for (std::size_t j = a; j < b; ++j)
      if (std::abs(m.recent[j]) > std::abs(best)) best = m.recent[j];
    view.waveform[i] = best;
  }

  if (const audio::SpeechEnhancer* e = m.pipeline->enhancer())
    m.quality =
        band_audibility(*e, m.long_term_power, double(block.volts.size()) / block.sample_rate_hz);
  view.quality_estimate = m.quality;

  next_sample_time_s_ = block.start_time_s + double(block.volts.size()) / block.sample_rate_hz;
  last_block_time_s_ = devices_.clock ? devices_.clock->now_s() : next_sample_time_s_;
  view.playing = sink_ != nullptr;
  if (sink_) {
    view.muted = sink_->muted();
    view.volume = sink_->volume();
  }
  if (devices.audio_status.empty() || devices.audio_status.rfind("recording failed", 0) != 0)
    devices.audio_status = sink_status_;
}

void EngineAudio::refresh(AudioView& view, DeviceStates& devices, double now_s) {
  if (devices.audio_status.empty()) devices.audio_status = sink_status_;
  if (view.playing && now_s - last_block_time_s_ > o_.playing_hold_s) view.playing = false;
  if (sink_) {
    view.muted = sink_->muted();
    view.volume = sink_->volume();
  }
}

void EngineAudio::begin_idle_listening() {
  if (!devices_.velocity) return;
  idle_listening_ = true;
}

void EngineAudio::end_idle_listening() {
  idle_listening_ = false;
}

void EngineAudio::before_command(const Command& command) {
  const bool keeps_listening = std::visit(
      [](const auto& c) {
        using T = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<T, SetLaser>) return c.on;
        return std::is_same_v<T, SetPlayback> || std::is_same_v<T, StartRecording> ||
               std::is_same_v<T, StopRecording> || std::is_same_v<T, SetVelocityRange> ||
               std::is_same_v<T, SetFocusStep> || std::is_same_v<T, AddNoGoZone> ||
               std::is_same_v<T, ClearNoGoZones>;
      },
      command);
  if (!keeps_listening) end_idle_listening();
}

void EngineAudio::idle_tick(AudioView& view, DeviceStates& devices) {
  if (!idle_listening_ || !devices_.velocity) return;
  if (!devices.laser_on) {
    end_idle_listening();
    log_("info", "listening ended: the laser is off");
    return;
  }
  const double rate = devices_.velocity->sample_rate_hz();
  // At least one idle block; more when the engine fell behind the stream (a slow tick: frame
  // grabs under load), up to 0.5 s a tick, so the audio catches up instead of lagging until the
  // source's buffer overflows. Samples up to the clock's time exist, so this never waits longer.
  double read_s = o_.idle_block_s;
  if (devices_.clock && next_sample_time_s_ > 0.0)
    read_s = std::clamp(devices_.clock->now_s() - next_sample_time_s_, o_.idle_block_s, 0.5);
  const auto frames = std::size_t(std::max(1.0, std::round(read_s * rate)));
  auto block = devices_.velocity->read(frames, 2.0 * o_.idle_block_s + 1.0);
  if (!block) {
    end_idle_listening();
    devices.audio_status = "velocity: " + block.status().to_string();
    log_("warn", "listening ended: velocity source: " + block.status().to_string());
    return;
  }
  on_block(*block, view, devices);
}

void EngineAudio::set_playback(const SetPlayback& c, AudioView& view) {
  const double volume = std::isfinite(c.volume) ? std::clamp(c.volume, 0.0, 4.0) : 1.0;
  if (sink_) {
    sink_->set_muted(c.muted);
    sink_->set_volume(volume);
  }
  view.muted = c.muted;
  view.volume = volume;
}

void EngineAudio::start_recording(const StartRecording& c, AudioView& view, DeviceStates& devices) {
  Impl& m = *impl_;
  if (m.raw || m.enhanced) stop_recording(view, "a new recording was started");
  auto fail = [&](const std::string& why) {
    log_("error", "recording '" + c.path_stem + "': " + why);
    devices.audio_status = "recording failed: " + why;
    view.recording = false;
    view.recording_path.clear();
  };
  if (c.path_stem.empty()) return fail("empty file name");
  if (!devices_.velocity) return fail("no velocity source");
  std::string error;
  if (!ensure_pipeline(m, devices_, sink_, devices_.velocity->sample_rate_hz(), &error))
    return fail(error);
  const auto& pc = m.pipeline->config();
  const std::string raw_path = c.path_stem + "_raw.wav", audio_path = c.path_stem + "_audio.wav";
  // The stem's folder is made if missing (the UI's default stem is "recordings/take").
  if (const auto folder = std::filesystem::path(c.path_stem).parent_path(); !folder.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    if (ec) return fail("cannot make the folder '" + folder.string() + "': " + ec.message());
  }
  auto raw =
      audio::open_velocity_recording(raw_path, pc.input_rate_hz, pc.velocity_range_mm_s_per_v);
  if (!raw) return fail(raw.status().to_string());
  auto enhanced = audio::open_audio_recording(audio_path, pc.output_rate_hz);
  if (!enhanced) {
    (void)(*raw)->close();
    return fail(enhanced.status().to_string() + " (" + raw_path + " closed empty)");
  }
  m.raw = std::move(*raw);
  m.enhanced = std::move(*enhanced);
  view.recording = true;
  view.recording_path = audio_path;
  devices.audio_status = sink_status_;
  log_("info", "recording to " + raw_path + " and " + audio_path);
}

void EngineAudio::stop_recording(AudioView& view, const std::string& why) {
  Impl& m = *impl_;
  view.recording = false;
  if (!m.raw && !m.enhanced) return;
  std::string text = "recording " + why + ":";
  for (auto* r : {&m.raw, &m.enhanced}) {
    if (!*r) continue;
    const std::uint64_t frames = (*r)->frames_written();
    const std::string path = (*r)->path();
    const Status s = (*r)->close();
    text += " " + path + " (" + std::to_string(frames) + " frames" +
            (s.ok() ? ")" : ", close failed: " + s.to_string() + ")");
    r->reset();
  }
  if (log_) log_("info", text);
}

void EngineAudio::sync_velocity_range() {
  if (!impl_->pipeline || !devices_.ldv) return;
  if (auto r = devices_.ldv->velocity_range(); r && *r > 0.0)
    impl_->pipeline->set_velocity_range(*r);
}

#else  // built without ldv_audio

AudioSinkChoice make_null_audio_sink(const std::shared_ptr<Clock>&, const std::string&) {
  return {nullptr, "no audio layer in this build"};
}
struct EngineAudio::Impl {};
EngineAudio::EngineAudio(DeviceSet devices, const AudioSinkFactory&, LogFn log,
                         EngineAudioOptions options)
    : devices_(std::move(devices)), log_(std::move(log)), o_(options), impl_(new Impl) {
  sink_status_ = "no audio layer in this build";
}
EngineAudio::~EngineAudio() = default;
void EngineAudio::on_block(const VelocityBlock&, AudioView&, DeviceStates& devices) {
  devices.audio_status = sink_status_;
}
void EngineAudio::refresh(AudioView&, DeviceStates& devices, double) {
  devices.audio_status = sink_status_;
}
void EngineAudio::begin_idle_listening() {}
void EngineAudio::end_idle_listening() {}
void EngineAudio::before_command(const Command&) {}
void EngineAudio::idle_tick(AudioView&, DeviceStates&) {}
void EngineAudio::set_playback(const SetPlayback& c, AudioView& view) {
  view.muted = c.muted;
  view.volume = c.volume;
}
void EngineAudio::start_recording(const StartRecording&, AudioView& view, DeviceStates& devices) {
  view.recording = false;
  devices.audio_status = sink_status_;
  log_("error", "recording: " + sink_status_);
}
void EngineAudio::stop_recording(AudioView& view, const std::string&) {
  view.recording = false;
}
void EngineAudio::sync_velocity_range() {}

#endif

}  // namespace ldv::control
