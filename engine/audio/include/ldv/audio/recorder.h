#pragma once
// Crash-safe WAV recording through libsndfile. Samples reach the kernel on every write (libsndfile
// writes straight to the file descriptor) and the RIFF/data sizes in the header are rewritten
// every header_update_interval_s of audio, so a crash (even kill -9) leaves a valid file holding
// everything up to the last header update. Metadata (the velocity range of a raw recording) sits
// in the LIST/INFO comment, written before the data so it survives as well.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ldv/devices/status.h"

namespace ldv::audio {

enum class WavSampleFormat { float32, pcm16 };

struct WavRecorderConfig {
  std::string path;
  int sample_rate_hz = 48000;
  WavSampleFormat format = WavSampleFormat::float32;
  std::string title;
  std::string comment;
  double header_update_interval_s = 1.0;  // of audio; also done on flush() and close()
};

class WavRecorder {
 public:
  static Result<std::unique_ptr<WavRecorder>> open(const WavRecorderConfig& config);
  ~WavRecorder();  // closes (final header)
  Status write(std::span<const float> samples);
  Status write(std::span<const double> samples);
  Status flush();  // header update now
  Status close();
  std::uint64_t frames_written() const { return frames_; }
  const std::string& path() const { return config_.path; }

 private:
  WavRecorder(WavRecorderConfig config, void* sndfile);
  WavRecorderConfig config_;
  void* file_ = nullptr;  // SNDFILE*
  std::uint64_t frames_ = 0, frames_at_update_ = 0;
  std::vector<float> scratch_;
};

// A raw velocity recording: float WAV in m/s, the range in the comment
// ("ldv raw velocity; unit=m/s; velocity_range_mm_s_per_v=<r>").
Result<std::unique_ptr<WavRecorder>> open_velocity_recording(const std::string& path,
                                                             int sample_rate_hz,
                                                             double velocity_range_mm_s_per_v);
// The enhanced audio (float, full scale +-1).
Result<std::unique_ptr<WavRecorder>> open_audio_recording(const std::string& path,
                                                          int sample_rate_hz);

struct WavData {
  int sample_rate_hz = 0;
  int channels = 0;
  std::vector<float> samples;  // first channel
  std::string title, comment;
};
Result<WavData> read_wav(const std::string& path);
// The velocity range written by open_velocity_recording, if the comment has one.
std::optional<double> velocity_range_from_comment(const std::string& comment);

}  // namespace ldv::audio
