// Live audio in the engine thread on the simulated corridor (fast clock): a PickSurface on the
// metal box beside the talking person starts listening, the snapshots carry a waveform and a level,
// mute silences what is played, StartRecording/StopRecording write two readable WAV files of the
// expected rates, a bad path is reported (not thrown), and stopping the engine closes an open
// recording with everything in it.
#if __has_include("ldv/sim/sim_devices.h") && __has_include("ldv/audio/sink.h") && \
                                                            __has_include("ldv/vision/spot.h")
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <thread>

#include "ldv/audio/recorder.h"
#include "ldv/audio/sink.h"
#include "ldv/control/engine.h"
#include "ldv/sim/sim_camera.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/sim_ldv.h"
#include "ldv/sim/truth.h"
#include "ldv/sim/world.h"

namespace ldv::control {
namespace {

// A NullSink (device-time consumption) that also keeps what it was given, after volume and mute,
// as the device would play it.
class KeepingSink final : public audio::AudioSink {
 public:
  explicit KeepingSink(std::shared_ptr<Clock> clock) {
    audio::NullSinkConfig c;
    c.buffer_s = 0.25;
    inner_ = std::make_unique<audio::NullSink>(std::move(clock), c);
  }
  double sample_rate_hz() const override { return inner_->sample_rate_hz(); }
  audio::SinkStats stats() const override { return inner_->stats(); }
  Status write(std::span<const float> samples, std::stop_token stop) override {
    const float g = output_gain();
    {
      std::lock_guard lock(mutex_);
      for (float s : samples) played_.push_back(s * g);
    }
    return inner_->write(samples, stop);
  }
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return played_.size();
  }
  // Peak and count of non-zero samples in [from, to).
  std::pair<float, std::size_t> peak(std::size_t from, std::size_t to) const {
    std::lock_guard lock(mutex_);
    float p = 0;
    std::size_t nonzero = 0;
    for (std::size_t i = from; i < std::min(to, played_.size()); ++i) {
      p = std::max(p, std::abs(played_[i]));
      nonzero += played_[i] != 0.0f;
    }
    return {p, nonzero};
  }

 private:
  std::unique_ptr<audio::NullSink> inner_;
  mutable std::mutex mutex_;
  std::vector<float> played_;
};

// Polls the engine's snapshots (real time) until `ok` holds; a hang guard, not a timing check.
SnapshotPtr wait_for(const Engine& e, const std::function<bool(const Snapshot&)>& ok,
                     double real_timeout_s = 180.0) {
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(real_timeout_s));
  while (std::chrono::steady_clock::now() < until) {
    SnapshotPtr s = e.snapshot();
    if (ok(*s)) return s;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return nullptr;
}

bool logged(const Snapshot& s, const std::string& part) {
  for (const auto& l : s.log)
    if (l.text.find(part) != std::string::npos) return true;
  return false;
}

std::string last_log(const Snapshot& s) {
  return s.log.empty() ? std::string() : s.log.back().text;
}

double rms(const std::vector<float>& x) {
  double sum = 0;
  for (float v : x) sum += double(v) * v;
  return x.empty() ? 0.0 : std::sqrt(sum / double(x.size()));
}

TEST(EngineAudio, PickSurfaceListensPlaysMutesAndRecords) {
  std::shared_ptr<sim::World> world;
  auto clock = make_clock(true);
  DeviceSet d = sim::make_sim_devices_from_scene(sim::scene_path("corridor"), clock, 7, &world);
  ASSERT_TRUE(d.complete());
  auto* camera = dynamic_cast<sim::SimPtzCamera*>(d.camera.get());
  ASSERT_NE(camera, nullptr);
  ASSERT_TRUE(d.camera->grab().ok());
  // Where the metal box's front face is in the wide view (truth: the test's choice of pixel).
  const sim::Truth truth(world);
  const auto box_px = truth.project(camera->last_view(), Eigen::Vector3d(0.6, -0.35, 29.95));
  ASSERT_TRUE(box_px.has_value());
  std::printf("metal box front at pixel (%.1f, %.1f)\n", box_px->x(), box_px->y());

  std::shared_ptr<KeepingSink> sink;
  EngineOptions eo;
  eo.audio_sink = [&sink](const std::shared_ptr<Clock>& c) {
    sink = std::make_shared<KeepingSink>(c);
    return AudioSinkChoice{sink, "null sink (test)"};
  };
  const auto dir = std::filesystem::temp_directory_path() / "ldv_test_engine_audio";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string stem = (dir / "take1").string(), stem2 = (dir / "take2").string();
  {
    Engine engine(d, sim::dev_calibration_from_scene(*world), eo);
    ASSERT_NE(sink, nullptr);
    EXPECT_EQ(engine.snapshot()->devices.audio_status, "null sink (test)");
    engine.start();
    engine.push(PickSurface{box_px->x(), box_px->y()});
    // Listening with audio: a waveform, a level above the digital floor, playing.
    auto s = wait_for(engine, [](const Snapshot& x) {
      return x.mission_phase == "listening" && x.audio.waveform.size() >= 400 && x.audio.playing &&
             x.device_time_s > 0;
    });
    ASSERT_NE(s, nullptr) << "no listening with audio; last log: " << last_log(*engine.snapshot());
    EXPECT_GT(s->audio.level_dbfs, -60.0);
    const auto t = sim::ldv_truth(*d.ldv);
    ASSERT_TRUE(t.has_value());
    ASSERT_NE(t->hit.surface, nullptr);
    EXPECT_NE(t->hit.surface->name.find("metal box"), std::string::npos) << t->hit.surface->name;
    EXPECT_FALSE(s->audio.spectrum_db.empty());
    EXPECT_NEAR(s->audio.spectrum_max_hz, 8000.0, 100.0);

    // Record about 3 s of device time while the speaker talks.
    engine.push(StartRecording{stem});
    s = wait_for(engine, [](const Snapshot& x) { return x.audio.recording; });
    ASSERT_NE(s, nullptr) << last_log(*engine.snapshot());
    EXPECT_EQ(s->audio.recording_path, stem + "_audio.wav");
    const double t_rec = s->device_time_s;
    s = wait_for(engine, [&](const Snapshot& x) { return x.device_time_s > t_rec + 3.0; });
    ASSERT_NE(s, nullptr);
    std::printf("listening: level %.1f dBFS, SNR %.1f dB, quality %.3f, focus level %d\n",
                s->audio.level_dbfs, s->audio.snr_db, s->audio.quality_estimate,
                s->devices.signal_level);
    EXPECT_GT(s->audio.quality_estimate, 0.0);
    EXPECT_LE(s->audio.quality_estimate, 1.0);
    const std::size_t before_mute = sink->size();
    EXPECT_GT(sink->peak(0, before_mute).first, 0.01f) << "nothing audible was played";

    // Mute: everything played after the engine applied it is zero.
    engine.push(SetPlayback{true, 0.5});
    s = wait_for(engine, [](const Snapshot& x) { return x.audio.muted; });
    ASSERT_NE(s, nullptr);
    EXPECT_DOUBLE_EQ(s->audio.volume, 0.5);
    const std::size_t at_mute = sink->size();
    const double t_mute = s->device_time_s;
    s = wait_for(engine, [&](const Snapshot& x) { return x.device_time_s > t_mute + 1.0; });
    ASSERT_NE(s, nullptr);
    const std::size_t after_mute = sink->size();
    ASSERT_GT(after_mute, at_mute + 24000) << "playback stopped while muted";
    const auto [muted_peak, muted_nonzero] = sink->peak(at_mute, after_mute);
    EXPECT_EQ(muted_nonzero, 0u) << "peak " << muted_peak << " while muted";
    engine.push(SetPlayback{false, 1.0});
    engine.push(StopRecording{});
    s = wait_for(engine, [](const Snapshot& x) { return !x.audio.recording && !x.audio.muted; });
    ASSERT_NE(s, nullptr);
    EXPECT_TRUE(logged(*s, "take1_raw.wav")) << last_log(*s);

    // A bad path (a folder that cannot be made: a file is in the way) is reported and nothing
    // stops.
    std::ofstream(dir / "blocker") << "not a folder";
    engine.push(StartRecording{(dir / "blocker" / "x").string()});
    s = wait_for(engine, [](const Snapshot& x) {
      return x.devices.audio_status.rfind("recording failed", 0) == 0;
    });
    ASSERT_NE(s, nullptr) << engine.snapshot()->devices.audio_status;
    EXPECT_FALSE(s->audio.recording);
    EXPECT_TRUE(logged(*s, "blocker")) << last_log(*s);
    const std::uint64_t tick = s->tick;
    ASSERT_NE(wait_for(engine, [&](const Snapshot& x) { return x.tick > tick + 5; }), nullptr);

    // A recording still open when the engine stops is closed with everything in it.
    engine.push(StartRecording{stem2});
    s = wait_for(engine, [](const Snapshot& x) { return x.audio.recording; });
    ASSERT_NE(s, nullptr) << last_log(*engine.snapshot());
    const double t2 = s->device_time_s;
    ASSERT_NE(wait_for(engine, [&](const Snapshot& x) { return x.device_time_s > t2 + 1.5; }),
              nullptr);
    engine.stop();
  }

  for (const std::string& st : {stem, stem2}) {
    auto raw = audio::read_wav(st + "_raw.wav");
    ASSERT_TRUE(raw.ok()) << raw.status().to_string();
    auto enh = audio::read_wav(st + "_audio.wav");
    ASSERT_TRUE(enh.ok()) << enh.status().to_string();
    EXPECT_EQ(raw->sample_rate_hz, 48000);
    EXPECT_EQ(enh->sample_rate_hz, 48000);
    const double raw_s = double(raw->samples.size()) / raw->sample_rate_hz;
    const double enh_s = double(enh->samples.size()) / enh->sample_rate_hz;
    EXPECT_GT(raw_s, st == stem ? 3.0 : 1.4) << st;
    EXPECT_NEAR(enh_s, raw_s, 0.1) << st;
    const auto range = audio::velocity_range_from_comment(raw->comment);
    ASSERT_TRUE(range.has_value()) << raw->comment;
    EXPECT_GT(*range, 0.0);
    // Raw velocity in m/s (micrometres per second), enhanced audio at a listening level.
    const double raw_rms = rms(raw->samples), enh_rms = rms(enh->samples);
    std::printf("%s: raw %.2f s rms %.3g m/s; audio %.2f s rms %.3g\n", st.c_str(), raw_s, raw_rms,
                enh_s, enh_rms);
    EXPECT_GT(raw_rms, 1e-9) << st;
    EXPECT_LT(raw_rms, 1e-2) << st;
    EXPECT_GT(enh_rms, 1e-3) << st;
    EXPECT_LE(enh_rms, 1.0) << st;
  }
  std::filesystem::remove_all(dir);
}

// Automatic mode: the mission's listening phase feeds the same audio path, and "playing" lapses
// once the mission stops.
TEST(EngineAudio, AutomaticModePlaysWhileTheMissionListens) {
  std::shared_ptr<sim::World> world;
  auto clock = make_clock(true);
  DeviceSet d = sim::make_sim_devices_from_scene(sim::scene_path("corridor"), clock, 7, &world);
  ASSERT_TRUE(d.complete());
  std::shared_ptr<KeepingSink> sink;
  EngineOptions eo;
  eo.audio_sink = [&sink](const std::shared_ptr<Clock>& c) {
    sink = std::make_shared<KeepingSink>(c);
    return AudioSinkChoice{sink, "null sink (test)"};
  };
  Engine engine(d, sim::dev_calibration_from_scene(*world), eo);
  engine.start();
  engine.push(SetAutomatic{true});
  auto s = wait_for(engine, [](const Snapshot& x) {
    return x.mission_phase == "listening" && x.audio.playing && x.audio.waveform.size() >= 400;
  });
  ASSERT_NE(s, nullptr) << "the mission never listened with audio; last log: "
                        << last_log(*engine.snapshot());
  const double t_listen = s->device_time_s;
  s = wait_for(engine, [&](const Snapshot& x) { return x.device_time_s > t_listen + 1.0; });
  ASSERT_NE(s, nullptr);
  std::printf("mission listening: level %.1f dBFS, SNR %.1f dB, quality %.3f, %zu samples played\n",
              s->audio.level_dbfs, s->audio.snr_db, s->audio.quality_estimate, sink->size());
  EXPECT_GT(s->audio.level_dbfs, -60.0);
  EXPECT_GT(sink->size(), 48000u / 2);
  EXPECT_GT(sink->peak(0, sink->size()).first, 0.01f);
  engine.push(SetAutomatic{false});
  s = wait_for(engine, [](const Snapshot& x) { return !x.automatic; });
  ASSERT_NE(s, nullptr);
  const double t_off = s->device_time_s;
  s = wait_for(engine, [&](const Snapshot& x) { return x.device_time_s > t_off + 1.0; });
  ASSERT_NE(s, nullptr);
  EXPECT_FALSE(s->audio.playing) << "still playing " << s->device_time_s - t_off
                                 << " s after the mission stopped";
  // The mission ran for seconds of real time: the status bar's engine rate has been measured.
  EXPECT_GT(s->engine_ticks_per_s, 0.0);
  engine.stop();
}

}  // namespace
}  // namespace ldv::control
#endif
