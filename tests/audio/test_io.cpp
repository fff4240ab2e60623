#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "ldv/audio/chain.h"
#include "ldv/audio/meter.h"
#include "ldv/audio/portaudio_io.h"
#include "ldv/audio/recorder.h"
#include "ldv/audio/sink.h"
#include "synth_speech.h"

namespace ldv::audio {
namespace {

std::string temp_path(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("ldv_audio_tests_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

TEST(Recorder, VelocityRoundTripWithRange) {
  const std::string path = temp_path("raw.wav");
  std::vector<float> v(4800);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = 1e-5f * std::sin(0.01f * float(i));
  {
    auto rec = open_velocity_recording(path, 48000, 2.0);
    ASSERT_TRUE(rec.ok()) << rec.status().to_string();
    ASSERT_TRUE((*rec)->write(std::span<const float>(v)).ok());
  }
  auto d = read_wav(path);
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  EXPECT_EQ(d->sample_rate_hz, 48000);
  ASSERT_EQ(d->samples.size(), v.size());
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(d->samples[i], v[i]) << i;  // float: exact
  auto range = velocity_range_from_comment(d->comment);
  ASSERT_TRUE(range.has_value()) << "comment: " << d->comment;
  EXPECT_DOUBLE_EQ(*range, 2.0);
}

TEST(Recorder, BadPathIsAClearError) {
  auto rec = open_audio_recording("/nonexistent-dir/x.wav", 16000);
  ASSERT_FALSE(rec.ok());
  EXPECT_EQ(rec.status().code(), StatusCode::io_error);
  EXPECT_NE(rec.status().message().find("/nonexistent-dir/x.wav"), std::string::npos);
}

// A child writes 2.5 s of audio through the recorder (header updated every second), tells the
// parent, and is killed with SIGKILL before it can close the file. The file must still open and
// hold at least the first 2 s intact, with its metadata.
TEST(Recorder, SurvivesSigkill) {
  const std::string path = temp_path("killed.wav");
  std::filesystem::remove(path);
  const int fs = 16000;
  int pipefd[2];
  ASSERT_EQ(pipe(pipefd), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  auto sample = [](std::size_t i) {
    return 0.5f * std::sin(2.0f * 3.14159265f * 440.0f * float(i) / 16000.0f);
  };
  if (pid == 0) {
    close(pipefd[0]);
    auto rec = open_velocity_recording(path, fs, 1.0);
    if (!rec.ok()) _exit(3);
    std::vector<float> block(160);
    std::size_t n = 0;
    for (int b = 0; b < 250; ++b) {  // 2.5 s
      for (auto& s : block) s = sample(n++);
      if (!(*rec)->write(std::span<const float>(block)).ok()) _exit(4);
    }
    const char c = 'w';
    if (write(pipefd[1], &c, 1) != 1) _exit(5);
    for (;;) pause();  // never closes: killed below
  }
  close(pipefd[1]);
  char c = 0;
  ASSERT_EQ(read(pipefd[0], &c, 1), 1) << "child did not finish writing";
  close(pipefd[0]);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  auto d = read_wav(path);
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  EXPECT_EQ(d->sample_rate_hz, fs);
  EXPECT_GE(d->samples.size(), std::size_t(2 * fs)) << "frames readable after kill -9";
  EXPECT_LE(d->samples.size(), std::size_t(2.5 * fs));
  for (std::size_t i = 0; i < d->samples.size(); ++i) ASSERT_EQ(d->samples[i], sample(i)) << i;
  EXPECT_TRUE(velocity_range_from_comment(d->comment).has_value()) << d->comment;
}

TEST(NullSink, ConsumesAtTheSampleRateOnTheClock) {
  auto clock = std::make_shared<FastClock>();
  NullSink sink(clock, {16000, 0.1, 0.02});
  std::vector<float> block(160, 0.1f);
  // A producer that delivers each 10 ms block when it is due never underruns.
  for (int b = 0; b < 1000; ++b) {
    clock->sleep_until(0.01 * b);
    ASSERT_TRUE(sink.write(block).ok());
  }
  EXPECT_EQ(sink.stats().underruns, 0u);
  EXPECT_NEAR(double(sink.stats().frames_played), 16000 * 9.99 - 160, 200);
  // A producer writing faster than real time is held back by the full buffer (device time).
  const double t0 = clock->now_s();
  for (int b = 0; b < 100; ++b) ASSERT_TRUE(sink.write(block).ok());
  EXPECT_NEAR(clock->now_s() - t0, 1.0 - 0.1, 0.03) << "1 s of audio into a 0.1 s buffer";
  // A stall longer than the buffer is an underrun.
  clock->sleep_for(0.5);
  ASSERT_TRUE(sink.write(block).ok());
  EXPECT_EQ(sink.stats().underruns, 1u);
  EXPECT_NEAR(double(sink.stats().silence_frames), 0.4 * 16000,
              200.0);  // 0.5 s stall - 0.1 s buffer
}

TEST(NullSink, FullBufferNeverStallsOnAFastClock) {
  // Odd block sizes into a full buffer: every write must return (no rounding livelock).
  auto clock = std::make_shared<FastClock>(0.1234567);
  NullSink sink(clock, {48000, 0.1, 0.016});
  std::vector<float> block(383, 0.1f);
  for (int b = 0; b < 2000; ++b)
    ASSERT_TRUE(sink.write(std::span<const float>(block).first(1 + b % 383)).ok());
  EXPECT_LE(sink.stats().buffered_s, 0.1 + 1e-9);
}

TEST(NullSink, VolumeAndMute) {
  auto clock = std::make_shared<FastClock>();
  NullSink sink(clock, {16000});
  std::vector<float> block(160, 0.5f);
  sink.set_volume(0.5);
  ASSERT_TRUE(sink.write(block).ok());
  EXPECT_FLOAT_EQ(sink.last_peak(), 0.25f);
  sink.set_muted(true);
  ASSERT_TRUE(sink.write(block).ok());
  EXPECT_FLOAT_EQ(sink.last_peak(), 0.0f);
}

TEST(Meter, LevelAndSpectrumOfASine) {
  const double fs = 16000;
  LiveMeter m(fs, 512, 64);
  std::vector<float> x(32000);
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = float(0.5 * std::sin(2 * std::numbers::pi * 1000.0 * double(i) / fs));
  m.push(x, std::nan(""));
  EXPECT_NEAR(m.latest().level_dbfs, 20 * std::log10(0.5 / std::sqrt(2.0)), 0.2);
  EXPECT_NEAR(m.latest().peak_dbfs, 20 * std::log10(0.5), 0.1);
  const auto& s = m.latest().spectrum_db;
  const auto peak = std::size_t(std::max_element(s.begin(), s.end()) - s.begin());
  EXPECT_EQ(peak, 32u);  // 1000 Hz / 31.25 Hz
  EXPECT_NEAR(s[peak], 20 * std::log10(0.5), 0.5);
  const Spectrogram sg = m.spectrogram();
  EXPECT_EQ(sg.columns, 64u);
  EXPECT_EQ(sg.db.size(), 64u * 257u);
}

// A stand-in velocity source for the chain (tests only): synthetic speech plus noise, in volts.
class SyntheticSource final : public VelocitySource {
 public:
  SyntheticSource(std::shared_ptr<Clock> clock, std::vector<double> velocity_m_s, double range)
      : clock_(std::move(clock)), v_(std::move(velocity_m_s)), range_(range) {}
  double sample_rate_hz() const override { return 48000; }
  Result<VelocityBlock> read(std::size_t frames, double) override {
    VelocityBlock b;
    b.start_time_s = double(pos_) / 48000.0;
    clock_->sleep_until(double(pos_ + frames) / 48000.0);
    for (std::size_t i = 0; i < frames; ++i, ++pos_)
      b.volts.push_back(float(v_[pos_ % v_.size()] * 1000.0 / range_));
    return b;
  }

 private:
  std::shared_ptr<Clock> clock_;
  std::vector<double> v_;
  double range_;
  std::size_t pos_ = 0;
};

TEST(Chain, RunsSourceToSinkAndRecords) {
  auto clock = std::make_shared<FastClock>();
  auto speech = test::add_white_noise(test::synth_speech(48000, 3.0, 41), 10.0, 42);
  for (double& v : speech) v *= 1e-5;  // ~10 um/s
  auto source = std::make_shared<SyntheticSource>(clock, speech, 1.0);
  auto sink = std::make_shared<NullSink>(clock, NullSinkConfig{16000});
  AudioChainConfig cfg;
  cfg.pipeline.velocity_range_mm_s_per_v = 1.0;
  cfg.raw_recording_path = temp_path("chain_raw.wav");
  cfg.audio_recording_path = temp_path("chain_audio.wav");
  auto chain = AudioChain::create(cfg, source, sink);
  ASSERT_TRUE(chain.ok()) << chain.status().to_string();
  ASSERT_TRUE((*chain)->run(6.0).ok());
  EXPECT_EQ(sink->stats().underruns, 0u);
  EXPECT_NEAR(clock->now_s(), 6.0, 0.01);
  EXPECT_GT((*chain)->meter().latest().peak_dbfs, -30.0);
  EXPECT_LT((*chain)->meter().latest().peak_dbfs, 0.0);
  chain.value().reset();  // closes the recordings
  auto raw = read_wav(cfg.raw_recording_path);
  ASSERT_TRUE(raw.ok());
  EXPECT_EQ(raw->samples.size(), 6u * 48000u);
  EXPECT_NEAR(raw->samples[1000], speech[1000], 1e-9);  // m/s, exactly what came in
  auto audio = read_wav(cfg.audio_recording_path);
  ASSERT_TRUE(audio.ok());
  EXPECT_EQ(audio->sample_rate_hz, 16000);
  EXPECT_NEAR(double(audio->samples.size()), 6.0 * 16000, 200);
  // The AGC brought ~10 um/s of speech to a normal listening level.
  double e = 0.0;
  for (std::size_t i = 48000; i < audio->samples.size(); ++i)
    e += double(audio->samples[i]) * audio->samples[i];
  const double level_dbfs = 10.0 * std::log10(e / double(audio->samples.size() - 48000));
  EXPECT_GT(level_dbfs, -35.0);
  EXPECT_LT(level_dbfs, -15.0);
}

TEST(Chain, RejectsMismatchedRates) {
  auto clock = std::make_shared<FastClock>();
  auto source = std::make_shared<SyntheticSource>(clock, std::vector<double>(100, 0.0), 1.0);
  auto sink = std::make_shared<NullSink>(clock, NullSinkConfig{48000});
  AudioChainConfig cfg;  // outputs 16 kHz
  auto chain = AudioChain::create(cfg, source, sink);
  ASSERT_FALSE(chain.ok());
  EXPECT_EQ(chain.status().code(), StatusCode::invalid_argument);
}

TEST(PortAudio, UnknownDeviceIsAClearError) {
  PortAudioSinkConfig c;
  c.device = "no-such-device-xyz";
  auto sink = PortAudioSink::open(c);
  ASSERT_FALSE(sink.ok());
  EXPECT_NE(sink.status().message().find("PortAudio"), std::string::npos)
      << sink.status().to_string();
  auto devices = list_audio_devices();  // may be empty on CI; must not crash
  if (devices.ok()) {
    for (const auto& d : *devices) EXPECT_GE(d.index, 0);
  }
}

}  // namespace
}  // namespace ldv::audio
