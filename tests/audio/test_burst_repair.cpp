// Burst repair (speckle dropouts and smooth pulses in the raw velocity): repairs what it should,
// leaves speech alone, streams independently of the block size with the delay it declares, and
// the pipeline runs it by default.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ldv/audio/biquad.h"
#include "ldv/audio/burst_repair.h"
#include "ldv/audio/pipeline.h"
#include "synth_speech.h"

namespace ldv::audio {
namespace {

using test::synth_speech;

constexpr double kFs = 48000.0;

// Speech at ~1 um/s plus a floor of comparable in-band power that rises with f (first difference
// of white noise, like the simulated LDV's), both in m/s.
std::vector<double> ldv_like(double seconds, std::uint32_t seed) {
  std::vector<double> x = synth_speech(kFs, seconds, seed);
  const double r = test::rms(x);
  std::mt19937 rng(seed + 100);
  std::normal_distribution<double> g(0.0, 1.0);
  double prev = 0.0;
  for (double& v : x) {
    const double w = g(rng);
    v = v / r * 1e-6 + 4e-6 * (w - prev);
    prev = w;
  }
  return x;
}

std::vector<double> run(BurstRepair& b, const std::vector<double>& x, std::size_t block) {
  std::vector<double> out;
  for (std::size_t i = 0; i < x.size(); i += block)
    b.process(std::span<const double>(x).subspan(i, std::min(block, x.size() - i)), out);
  return out;
}

double band_energy(const std::vector<double>& x, std::size_t from, std::size_t to) {
  BiquadCascade bp = butterworth_bandpass(4, 300.0, 3000.0, kFs);
  double e = 0.0;
  for (std::size_t i = 0; i < std::min(to, x.size()); ++i) {
    const double y = bp.process(x[i]);
    if (i >= from) e += y * y;
  }
  return e;
}

TEST(BurstRepair, RemovesDropoutsAndSmoothPulses) {
  const std::vector<double> clean = ldv_like(3.0, 1);
  std::vector<double> x = clean;
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  // Dropout: 3 ms of white hiss at 60 um/s per sample (the no-carrier output), at 1.0 s.
  const std::size_t d0 = 48000, d1 = d0 + 144;
  for (std::size_t i = d0; i < d1; ++i) x[i] = 60e-6 * g(rng);
  // Smooth pulse: a raised cosine 0.25 ms wide carrying a 50 nm displacement jump, at 2.0 s
  // (too smooth for SpikeRepair's sample-to-sample test).
  const std::size_t p0 = 96000, len = 12;
  for (std::size_t k = 0; k < len; ++k)
    x[p0 + k] += 50e-9 / (len / kFs) * (1.0 - std::cos(2.0 * M_PI * (k + 0.5) / len));
  BurstRepair b({}, kFs);
  std::vector<double> y = run(b, x, 384);
  const std::size_t d = b.latency_samples();
  ASSERT_EQ(y.size(), x.size());
  y.erase(y.begin(), y.begin() + std::ptrdiff_t(d));  // align with the input
  EXPECT_EQ(b.stats().bursts, 2u);
  // In-band energy around each event, against the same stretch without it.
  for (auto [a, z] : {std::pair{d0, d1}, std::pair{p0, p0 + len}}) {
    const double before = band_energy(x, a - 480, z + 480);
    const double after = band_energy(y, a - 480, z + 480);
    const double reference = band_energy(clean, a - 480, z + 480);
    EXPECT_GT(before, 50.0 * reference) << "the event is large in band";
    EXPECT_LT(after, 3.0 * reference)
        << "at " << a << ": before " << before << " after " << after << " clean " << reference;
  }
  // Nothing else was touched: at most 3 ms each event plus margins.
  EXPECT_LT(b.stats().samples_repaired, 2u * 480u);
}

TEST(BurstRepair, LeavesSpeechAloneAndStreamsWithItsDelay) {
  const std::vector<double> x = ldv_like(6.0, 2);
  BurstRepair a({}, kFs), c({}, kFs);
  const std::vector<double> ya = run(a, x, 384);
  const std::vector<double> yc = run(c, x, 1001);
  EXPECT_EQ(ya, yc) << "independent of the block size";
  EXPECT_EQ(a.stats().bursts, 0u) << a.stats().samples_repaired << " samples repaired";
  const std::size_t d = a.latency_samples();
  EXPECT_LT(double(d) / kFs, 0.016) << "bounded look-ahead";
  for (std::size_t i = 0; i + d < x.size(); i += 997) ASSERT_EQ(ya[i + d], x[i]) << i;
}

TEST(BurstRepair, ConfigErrorsAndPipelineDefault) {
  std::string error;
  BurstRepairConfig bad;
  bad.threshold = 0.5;
  EXPECT_FALSE(bad.is_valid(&error));
  EXPECT_NE(error.find("threshold"), std::string::npos) << error;
  PipelineConfig pc;
  EXPECT_TRUE(pc.burst_repair);
  pc.bursts.max_burst_s = 0.0;
  EXPECT_FALSE(pc.is_valid(&error));
  EXPECT_THROW(VoicePipeline{pc}, std::invalid_argument);
  // The pipeline's delay includes the repair's look-ahead.
  PipelineConfig with, without;
  without.burst_repair = false;
  const BurstRepair probe({}, with.input_rate_hz);
  EXPECT_NEAR(VoicePipeline(with).latency_s() - VoicePipeline(without).latency_s(),
              double(probe.latency_samples()) / with.input_rate_hz, 1e-9);
}

}  // namespace
}  // namespace ldv::audio
