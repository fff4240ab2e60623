// The simulated velocity output: device-timed blocks, speech through the surface (1/r, delay),
// scaling by the decoder range, clipping, noise floor against level, speckle events,
// determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "ldv/sim/speech.h"
#include "test_ldv_support.h"

namespace ldv::sim::test {
namespace {

Eigen::Vector3d panel_centre() {
  return target_centre(12, 15);
}

std::vector<float> read_all(VelocitySource& src, std::size_t total, std::size_t block) {
  std::vector<float> out;
  while (out.size() < total) {
    auto b = src.read(std::min(block, total - out.size()));
    EXPECT_TRUE(b.ok()) << b.status().to_string();
    if (!b.ok()) break;
    out.insert(out.end(), b->volts.begin(), b->volts.end());
  }
  return out;
}

double rms(const std::vector<float>& x) {
  double s = 0;
  for (float v : x) s += double(v) * v;
  return std::sqrt(s / std::max<std::size_t>(1, x.size()));
}

// Least-squares gain of y against x.
double gain(const std::vector<float>& y, const std::vector<float>& x) {
  double xy = 0, xx = 0;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    xy += double(x[i]) * y[i];
    xx += double(x[i]) * x[i];
  }
  return xy / xx;
}

TEST(LdvSpeech, LoadsAndResamplesTo48k) {
  const auto path = std::filesystem::path(LDV_SOURCE_DIR) / "assets/speech/phrase_a.wav";
  SpeechClip clip = load_speech(path, 48000);
  EXPECT_EQ(clip.sample_rate_hz, 48000);
  EXPECT_GT(clip.duration_s(), 1.0);
  EXPECT_LT(clip.duration_s(), 8.0);
  normalise_active_rms(clip);
  EXPECT_GT(rms(clip.samples), 0.3);
  EXPECT_LT(rms(clip.samples), 1.0);
  EXPECT_THROW(load_speech("/nonexistent.wav"), SceneError);
  // A 1 kHz tone survives 16k -> 48k resampling with its amplitude.
  std::vector<float> tone(1600);
  for (std::size_t i = 0; i < tone.size(); ++i)
    tone[i] = float(std::sin(2 * M_PI * 1000 * i / 16000.0));
  const auto up = resample(tone, 16000, 48000);
  ASSERT_EQ(up.size(), 4800u);
  std::vector<float> mid(up.begin() + 600, up.end() - 600);
  EXPECT_NEAR(rms(mid), std::sqrt(0.5), 0.01);
}

TEST(LdvSpeech, PressureFallsAs1OverRWithDelay) {
  auto world = std::make_shared<World>(ldv_test_scene(), 1);
  const auto people = world->people_at(2.0);
  ASSERT_EQ(people.size(), 1u);
  const Eigen::Vector3d mouth = people[0].mouth_world;
  const double start = 1.0;
  const std::size_t n = 48000;
  const auto at1m = clean_speech_pa_at_1m(*world, kTalker, start, n);
  ASSERT_EQ(at1m.size(), n);
  // Active RMS of 20 mPa at 60 dB SPL: the whole-clip RMS including pauses is a bit lower.
  EXPECT_GT(rms(at1m), 0.006);
  EXPECT_LT(rms(at1m), 0.03);
  for (int delay_samples : {280, 1120}) {  // r of about 2 m and 8 m
    const double r = delay_samples * kSpeedOfSound_m_s / 48000.0;
    const Eigen::Vector3d p = mouth + Eigen::Vector3d(r, 0, 0);
    const auto at = clean_speech_pa_at(*world, kTalker, p, start, n);
    const auto delay = static_cast<std::size_t>(delay_samples);
    // at[i + delay] == at1m[i] / r
    std::vector<float> shifted(at.begin() + delay, at.end());
    std::vector<float> ref(at1m.begin(), at1m.end() - delay);
    EXPECT_NEAR(gain(shifted, ref), 1.0 / r, 0.01 / r) << "r=" << r;
    double e = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) e += std::pow(shifted[i] - ref[i] / r, 2);
    const double residual_ok = std::sqrt(e / ref.size());
    EXPECT_LT(residual_ok, 0.005 * rms(ref) / r) << "r=" << r;
  }
  EXPECT_TRUE(clean_speech_pa_at_1m(*world, 99, 0, 10).empty());
}

TEST(LdvVelocity, BlocksAreDeviceTimedAndContiguous) {
  Rig r = make_rig(1, false);
  auto src = make_sim_velocity_source(r.world, r.clock, r.ldv, 1);
  EXPECT_EQ(src->sample_rate_hz(), 48000);
  r.clock->sleep_until(2.0);
  auto a = src->read(480);
  ASSERT_TRUE(a.ok());
  EXPECT_NEAR(a->start_time_s, 2.0, 1e-9);
  EXPECT_NEAR(r.clock->now_s(), 2.01, 1e-9) << "read waits until its samples exist";
  auto b = src->read(4800);
  ASSERT_TRUE(b.ok());
  EXPECT_NEAR(b->start_time_s, 2.01, 1e-9);
  EXPECT_EQ(b->volts.size(), 4800u);
  EXPECT_EQ(b->dropped_samples, 0u);
  EXPECT_NEAR(r.clock->now_s(), 2.11, 1e-9);
  EXPECT_EQ(src->read(48000, 0.5).status().code(), StatusCode::timeout);
  // A reader that falls far behind loses the oldest samples, and says so.
  r.clock->sleep_for(20.0);
  auto c = src->read(480);
  ASSERT_TRUE(c.ok());
  EXPECT_GT(c->dropped_samples, 0u);
  EXPECT_NEAR(c->start_time_s, r.clock->now_s() - 8.0, 1e-3) << "an 8 s capture buffer";
}

TEST(LdvVelocity, SpeechOnThePanelScaledByMobilityAndRange) {
  for (double range : {1.0, 10.0}) {
    Rig r = make_rig(2);
    point(r, panel_centre());
    const auto t = ldv_truth(*r.ldv);
    ASSERT_TRUE(t && t->hit.hit && t->hit.surface_id == kSpeechPanel);
    ASSERT_TRUE(r.ldv->set_focus_step(static_cast<int>(std::lround(t->best_focus_step))).ok());
    ASSERT_TRUE(r.ldv->set_velocity_range(range).ok());
    auto src = make_sim_velocity_source(r.world, r.clock, r.ldv, 2);
    r.clock->sleep_until(1.0);
    const std::size_t n = 48000;
    const auto volts = read_all(*src, n, 960);
    const auto p = clean_speech_pa_at(*r.world, kTalker, t->hit.point_world, 1.0, n);
    // volts = mobility * p * cos / range
    const double expected = 1e-3 * t->hit.incidence_cos / (range * 1e-3);
    EXPECT_NEAR(gain(volts, p), expected, 0.03 * expected) << "range " << range;
  }
}

TEST(LdvVelocity, ClipsAtTenVolts) {
  Scene sc = ldv_test_scene();
  for (SurfaceSpec& s : sc.surfaces)
    if (s.id == kSpeechPanel) s.mobility_m_s_per_pa = 10.0;  // absurdly soft: 100 mm/s at 10 mPa
  Rig r;
  r.world = std::make_shared<World>(sc, 3);
  r.clock = std::make_shared<FastClock>();
  r.ldv = make_sim_vibrometer(r.world, r.clock, 3);
  point(r, panel_centre());
  ASSERT_TRUE(
      r.ldv->set_focus_step(static_cast<int>(std::lround(ldv_truth(*r.ldv)->best_focus_step)))
          .ok());
  auto src = make_sim_velocity_source(r.world, r.clock, r.ldv, 3);
  r.clock->sleep_until(1.0);
  const auto volts = read_all(*src, 24000, 2400);
  float lo = 0, hi = 0;
  for (float v : volts) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_EQ(hi, 10.0f);
  EXPECT_EQ(lo, -10.0f);
}

// Power of x in [f1, f2] (Welch: 4096-sample Hann segments, half overlap), one-sided.
double band_power(const std::vector<float>& x, double fs, double f1, double f2) {
  const std::size_t n = 4096;
  std::vector<double> w(n);
  double w2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    w[i] = 0.5 - 0.5 * std::cos(2 * M_PI * i / n);
    w2 += w[i] * w[i];
  }
  const auto k1 = static_cast<std::size_t>(std::ceil(f1 * n / fs));
  const auto k2 = static_cast<std::size_t>(std::floor(f2 * n / fs));
  double acc = 0;
  int segments = 0;
  for (std::size_t s = 0; s + n <= x.size(); s += n / 2, ++segments) {
    for (std::size_t k = k1; k <= k2; ++k) {
      double re = 0, im = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const double a = 2 * M_PI * double(k * i % n) / n;
        re += w[i] * x[s + i] * std::cos(a);
        im -= w[i] * x[s + i] * std::sin(a);
      }
      acc += 2.0 * (re * re + im * im) / (double(n) * w2);
    }
  }
  return acc / std::max(segments, 1);
}

TEST(LdvVelocity, NoiseFloorIsAnInBandFigureThatFollowsTheLevel) {
  // No talker, no speckle events: the output is the LDV's floor plus the sound card's noise.
  // The paper's figures are in-band RMS totals over its 300-3000 Hz voice band (sim_ldv.h).
  LevelModelParams quiet_events;
  quiet_events.spike_rate_at_zero_level_hz = 0.0;
  quiet_events.moving_events_per_diameter = 0.0;
  struct Floor {
    double level = 0, inband = 0, low = 0, high = 0;
  };
  auto measure = [&](const Eigen::Vector3d& target) {
    Rig r = make_rig(4, false, quiet_events);
    point(r, target);
    const auto t = ldv_truth(*r.ldv);
    EXPECT_TRUE(r.ldv->set_focus_step(static_cast<int>(std::lround(t->best_focus_step))).ok());
    Floor f;
    f.level = ldv_truth(*r.ldv)->true_level;
    auto src = make_sim_velocity_source(r.world, r.clock, r.ldv, 4);
    r.clock->sleep_until(1.0);
    auto v = read_all(*src, 20480, 4096);
    for (float& x : v) x *= 1e-3f;  // m/s at 1 mm/s/V
    f.inband = std::sqrt(band_power(v, 48000, 300, 3000));
    f.low = band_power(v, 48000, 300, 600);
    f.high = band_power(v, 48000, 2400, 3000);
    return f;
  };
  const LevelModelParams p;
  EXPECT_NEAR(velocity_noise_inband_rms(512, 1, p), 0.02e-6, 0.002e-6) << "paper: 0.02 um/s";
  // The sound card's white noise, in band, at 1 mm/s/V.
  const double adc = p.adc_noise_v_rthz * 1e-3 * std::sqrt(2700.0);
  const Floor retro = measure(target_centre(30, -8));
  const Floor wall = measure(target_centre(30, 8));
  EXPECT_GT(retro.level, 500);
  const double retro_model = std::hypot(velocity_noise_inband_rms(retro.level, 1, p), adc);
  EXPECT_NEAR(retro.inband, retro_model, 0.15 * retro_model);
  const double wall_model = std::hypot(velocity_noise_inband_rms(wall.level, 1, p), adc);
  EXPECT_NEAR(wall.inband, wall_model, 0.15 * wall_model) << "level " << wall.level;
  EXPECT_GT(wall.level, 10);
  EXPECT_LT(wall.level, 25);
  EXPECT_GT(wall.inband, 0.5e-6) << "paper: on the order of 1 um/s untreated";
  EXPECT_LT(wall.inband, 2.0e-6);
  EXPECT_GT(wall.inband / retro.inband, 5.0);
  // FM-discriminator spectrum, density ~ f: power in 2400-3000 Hz over 300-600 Hz is
  // (3000^3 - 2400^3) / (600^3 - 300^3) = 70 (a white floor would give 2).
  EXPECT_NEAR(wall.high / wall.low, 70.0, 20.0);
  // The density helper agrees with that shape and with the in-band figure.
  const double d1 = velocity_noise_density_at(500, wall.level, 1, p);
  const double d2 = velocity_noise_density_at(2000, wall.level, 1, p);
  EXPECT_NEAR(d2 / d1, 4.0, 0.1);
  double integral = 0;
  for (double f = 300.5; f < 3000; f += 1.0)
    integral += std::pow(velocity_noise_density_at(f, wall.level, 1, p), 2);
  EXPECT_NEAR(std::sqrt(integral), velocity_noise_inband_rms(wall.level, 1, p),
              0.01 * velocity_noise_inband_rms(wall.level, 1, p));
}

TEST(LdvVelocity, SpeckleEventsWhenTheSpotMovesAndAtLowLevel) {
  auto spikes = [](bool moving, const Eigen::Vector3d& target) {
    Rig r = make_rig(5, false);
    point(r, target);
    const auto t = ldv_truth(*r.ldv);
    EXPECT_TRUE(r.ldv->set_focus_step(static_cast<int>(std::lround(t->best_focus_step))).ok());
    auto src = make_sim_velocity_source(r.world, r.clock, r.ldv, 5);
    r.clock->sleep_until(1.0);
    if (moving) {
      const geom::PanTilt a = aim_at(*r.world, target);
      PtuMotion m;
      m.start_time_s = 1.0;
      m.from = a;
      m.to = {a.pan_rad + 0.004, a.tilt_rad};
      m.pan_speed_rad_s = 0.004;  // 0.2 deg/s for a second: the spot slides ~0.25 m
      m.tilt_speed_rad_s = 0.004;
      m.accel_rad_s2 = 1.0;
      r.world->set_ptu_motion(m);
    }
    const auto v = read_all(*src, 48000, 4800);
    // Count samples far outside the noise (robust sigma).
    std::vector<float> a(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) a[i] = std::abs(v[i]);
    std::vector<float> s = a;
    std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
    const double sigma = s[s.size() / 2] / 0.6745;
    int n = 0;
    for (float x : a)
      if (x > 8 * sigma) ++n;
    return n;
  };
  const int still_retro = spikes(false, target_centre(30, -8));
  const int moving_retro = spikes(true, target_centre(30, -8));
  EXPECT_LE(still_retro, 2);
  EXPECT_GT(moving_retro, 20 + still_retro) << still_retro << " vs " << moving_retro;
}

TEST(LdvVelocity, DeterministicAndIndependentOfBlockSize) {
  auto run = [](std::uint64_t seed, std::size_t block) {
    Rig r = make_rig(seed);
    point(r, panel_centre());
    EXPECT_TRUE(
        r.ldv->set_focus_step(static_cast<int>(std::lround(ldv_truth(*r.ldv)->best_focus_step)))
            .ok());
    auto src = make_sim_velocity_source(r.world, r.clock, r.ldv, seed);
    r.clock->sleep_until(1.0);
    return read_all(*src, 9600, block);
  };
  const auto a = run(6, 480);
  EXPECT_EQ(a, run(6, 480));
  EXPECT_EQ(a, run(6, 1234));
  EXPECT_NE(a, run(7, 480));
}

}  // namespace
}  // namespace ldv::sim::test
