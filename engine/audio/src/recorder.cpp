#include "ldv/audio/recorder.h"

#include <sndfile.h>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace ldv::audio {

WavRecorder::WavRecorder(WavRecorderConfig config, void* sndfile)
    : config_(std::move(config)), file_(sndfile) {}

WavRecorder::~WavRecorder() {
  (void)close();
}

Result<std::unique_ptr<WavRecorder>> WavRecorder::open(const WavRecorderConfig& config) {
  if (config.sample_rate_hz <= 0)
    return Status(StatusCode::invalid_argument,
                  "WavRecorder: sample rate must be positive for '" + config.path + "'");
  SF_INFO info{};
  info.samplerate = config.sample_rate_hz;
  info.channels = 1;
  info.format = SF_FORMAT_WAV |
                (config.format == WavSampleFormat::float32 ? SF_FORMAT_FLOAT : SF_FORMAT_PCM_16);
  SNDFILE* f = sf_open(config.path.c_str(), SFM_WRITE, &info);
  if (!f)
    return Status(StatusCode::io_error,
                  "WavRecorder: cannot create '" + config.path + "': " + sf_strerror(nullptr));
  // Strings set before the first sample go into the header (before the data chunk).
  if (!config.title.empty()) sf_set_string(f, SF_STR_TITLE, config.title.c_str());
  if (!config.comment.empty()) sf_set_string(f, SF_STR_COMMENT, config.comment.c_str());
  sf_set_string(f, SF_STR_SOFTWARE, "ldv-workstation ldv_audio");
  if (config.format == WavSampleFormat::pcm16) sf_command(f, SFC_SET_CLIPPING, nullptr, SF_TRUE);
  sf_command(f, SFC_UPDATE_HEADER_NOW, nullptr, 0);
  return std::unique_ptr<WavRecorder>(new WavRecorder(config, f));
}

Status WavRecorder::write(std::span<const float> samples) {
  if (!file_) return Status(StatusCode::io_error, "WavRecorder: '" + config_.path + "' is closed");
  auto* f = static_cast<SNDFILE*>(file_);
  const sf_count_t n = sf_writef_float(f, samples.data(), sf_count_t(samples.size()));
  if (n != sf_count_t(samples.size()))
    return Status(StatusCode::io_error,
                  "WavRecorder: write to '" + config_.path + "' failed: " + sf_strerror(f));
  frames_ += samples.size();
  if (double(frames_ - frames_at_update_) >=
      config_.header_update_interval_s * config_.sample_rate_hz)
    return flush();
  return {};
}

Status WavRecorder::write(std::span<const double> samples) {
  scratch_.assign(samples.begin(), samples.end());
  return write(std::span<const float>(scratch_));
}

Status WavRecorder::flush() {
  if (!file_) return Status(StatusCode::io_error, "WavRecorder: '" + config_.path + "' is closed");
  sf_command(static_cast<SNDFILE*>(file_), SFC_UPDATE_HEADER_NOW, nullptr, 0);
  frames_at_update_ = frames_;
  return {};
}

Status WavRecorder::close() {
  if (!file_) return {};
  const int err = sf_close(static_cast<SNDFILE*>(file_));
  file_ = nullptr;
  if (err != 0)
    return Status(StatusCode::io_error,
                  "WavRecorder: closing '" + config_.path + "': " + sf_error_number(err));
  return {};
}

Result<std::unique_ptr<WavRecorder>> open_velocity_recording(const std::string& path,
                                                             int sample_rate_hz,
                                                             double velocity_range_mm_s_per_v) {
  if (!(velocity_range_mm_s_per_v > 0.0))
    return Status(StatusCode::invalid_argument,
                  "velocity recording '" + path + "': range must be > 0 mm/s/V");
  WavRecorderConfig c;
  c.path = path;
  c.sample_rate_hz = sample_rate_hz;
  c.format = WavSampleFormat::float32;
  c.title = "LDV raw velocity";
  char buf[160];
  std::snprintf(buf, sizeof buf, "ldv raw velocity; unit=m/s; velocity_range_mm_s_per_v=%.9g",
                velocity_range_mm_s_per_v);
  c.comment = buf;
  return WavRecorder::open(c);
}

Result<std::unique_ptr<WavRecorder>> open_audio_recording(const std::string& path,
                                                          int sample_rate_hz) {
  WavRecorderConfig c;
  c.path = path;
  c.sample_rate_hz = sample_rate_hz;
  c.format = WavSampleFormat::float32;
  c.title = "LDV enhanced audio";
  c.comment = "ldv enhanced audio; unit=full scale";
  return WavRecorder::open(c);
}

Result<WavData> read_wav(const std::string& path) {
  SF_INFO info{};
  SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
  if (!f)
    return Status(StatusCode::io_error,
                  "read_wav: cannot open '" + path + "': " + sf_strerror(nullptr));
  WavData d;
  d.sample_rate_hz = info.samplerate;
  d.channels = info.channels;
  std::vector<float> inter(std::size_t(info.frames) * std::size_t(std::max(1, info.channels)));
  const sf_count_t got = sf_readf_float(f, inter.data(), info.frames);
  d.samples.resize(std::size_t(got));
  for (sf_count_t i = 0; i < got; ++i)
    d.samples[std::size_t(i)] = inter[std::size_t(i) * std::size_t(info.channels)];
  if (const char* s = sf_get_string(f, SF_STR_TITLE)) d.title = s;
  if (const char* s = sf_get_string(f, SF_STR_COMMENT)) d.comment = s;
  sf_close(f);
  return d;
}

std::optional<double> velocity_range_from_comment(const std::string& comment) {
  const std::string key = "velocity_range_mm_s_per_v=";
  const auto p = comment.find(key);
  if (p == std::string::npos) return std::nullopt;
  try {
    const double v = std::stod(comment.substr(p + key.size()));
    if (v > 0.0 && std::isfinite(v)) return v;
  } catch (...) {
  }
  return std::nullopt;
}

}  // namespace ldv::audio
