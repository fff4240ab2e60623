// The enhancer's speech-presence gate (the bins above gate_above_hz follow the frame's SNR in the
// detection band) and its handling of digital silence in the noise tracker, on known signals.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "ldv/audio/biquad.h"
#include "ldv/audio/dynamics.h"
#include "ldv/audio/enhancer.h"

namespace ldv::audio {
namespace {

constexpr double kFs = 16000.0;

double power(const std::vector<double>& x, double t0, double t1) {
  double e = 0.0;
  const auto a = std::size_t(t0 * kFs), b = std::size_t(t1 * kFs);
  for (std::size_t i = a; i < b; ++i) e += x[i] * x[i];
  return e / double(b - a);
}

// White noise (sigma 0.1) for 6 s, a loud 600 Hz tone (the "voiced speech" in the detection
// band) during [2, 3) and [4, 5) s, and a weak 2.5 kHz tone all the time (a high-band component
// whose level the gate must change).
std::vector<double> gate_signal() {
  std::mt19937 rng(21);
  std::normal_distribution<double> g(0.0, 0.1);
  std::vector<double> x(std::size_t(6.0 * kFs));
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = double(i) / kFs;
    const bool on = (t >= 2.0 && t < 3.0) || (t >= 4.0 && t < 5.0);
    x[i] = g(rng) + 0.03 * std::sin(2.0 * std::numbers::pi * 2500.0 * t) +
           (on ? 1.0 * std::sin(2.0 * std::numbers::pi * 600.0 * t) : 0.0);
  }
  return x;
}

struct GateRun {
  std::vector<double> out_high;  // output high-passed at 2 kHz, delay removed
  std::vector<double> gate;      // gate value per 160-sample block
};

GateRun run(const EnhancerConfig& c, const std::vector<double>& x) {
  SpeechEnhancer e(c, kFs);
  GateRun r;
  std::vector<double> out;
  for (std::size_t i = 0; i < x.size(); i += 160) {
    e.process(std::span<const double>(x).subspan(i, 160), out);
    r.gate.push_back(e.gate());
  }
  BiquadCascade hp = butterworth_highpass(4, 2000.0, kFs);
  hp.process(out);
  r.out_high.assign(out.begin() + std::ptrdiff_t(e.latency_samples()), out.end());
  return r;
}

TEST(EnhancerGate, ClosesTheHighBandsWhenTheDetectionBandHasNoSpeech) {
  EnhancerConfig c;
  c.presence_gate = true;
  const GateRun r = run(c, gate_signal());
  // Gate per 10 ms block: closed (-15 dB = 0.178) in the noise-only stretches once the tracker
  // has settled, open while the tone is on.
  const double closed = std::pow(10.0, c.gate_depth_db / 20.0);
  for (double t : {1.8, 3.5, 3.9, 5.5}) {
    const double v = r.gate[std::size_t(t * 100.0)];
    EXPECT_NEAR(v, closed, 0.02) << "gate at " << t << " s";
  }
  for (double t : {2.2, 2.8, 4.5}) {
    const double v = r.gate[std::size_t(t * 100.0)];
    EXPECT_GT(v, 0.95) << "gate at " << t << " s";
  }
  // The high band's output drops by the gate depth between speech and no speech.
  const double on = power(r.out_high, 4.2, 4.9), off = power(r.out_high, 3.3, 3.9);
  const double drop_db = 10.0 * std::log10(off / on);
  EXPECT_LT(drop_db, -10.0) << "high band, no speech vs speech: " << drop_db << " dB";
  EXPECT_GT(drop_db, -20.0) << "high band, no speech vs speech: " << drop_db << " dB";

  // Without the gate the high band (noise and the weak tone only) keeps its level.
  c.presence_gate = false;
  const GateRun u = run(c, gate_signal());
  const double u_db = 10.0 * std::log10(power(u.out_high, 3.3, 3.9) / power(u.out_high, 4.2, 4.9));
  EXPECT_NEAR(u_db, 0.0, 3.0) << "ungated high band, no speech vs speech";
  EXPECT_DOUBLE_EQ(u.gate.back(), 1.0);
}

TEST(EnhancerGate, ConfigValidation) {
  EnhancerConfig c;
  c.presence_gate = true;
  std::string err;
  EXPECT_TRUE(c.is_valid(&err)) << err;
  c.gate_snr_high_db = c.gate_snr_low_db;
  EXPECT_FALSE(c.is_valid(&err));
  c = {};
  c.presence_gate = true;
  c.gate_detect_high_hz = c.gate_detect_low_hz;
  EXPECT_FALSE(c.is_valid(&err));
  c = {};
  c.presence_gate = true;
  c.gate_depth_db = 3.0;
  EXPECT_FALSE(c.is_valid(&err));
  c = {};
  c.presence_gate = true;
  c.gate_release = 1.0;
  EXPECT_FALSE(c.is_valid(&err));
  AgcConfig a;
  a.level_tau_s = 0.0;
  EXPECT_FALSE(a.is_valid(&err));
}

// A stream that starts with digital silence (the repair stages' look-ahead in the pipeline, or a
// zero-filled gap) must not pull the minimum-statistics noise estimate to zero for a window.
TEST(Enhancer, LeadingZerosDoNotBlindTheNoiseTracker) {
  std::mt19937 rng(8);
  std::normal_distribution<double> g(0.0, 0.1);
  std::vector<double> x(std::size_t(0.5 * kFs), 0.0);
  for (std::size_t i = 0; i < std::size_t(1.2 * kFs); ++i) x.push_back(g(rng));
  SpeechEnhancer e({}, kFs);  // window_s 1.5: the zeros would still be inside it
  std::vector<double> out;
  e.process(x, out);
  const double expected = 0.01 * 256 / 2.0;  // see NoiseEstimateTracksTheFloor
  double mean = 0.0;
  for (std::size_t k = 10; k < 120; ++k) mean += e.noise_power()[k];
  mean /= 110.0;
  EXPECT_NEAR(10.0 * std::log10(mean / expected), 0.0, 3.0)
      << "noise estimate 1.2 s after 0.5 s of zeros, vs true power";
}

}  // namespace
}  // namespace ldv::audio
