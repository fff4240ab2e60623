#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ldv/audio/quality.h"
#include "synth_speech.h"

namespace ldv::audio {
namespace {

using test::add_white_noise;
using test::synth_speech;

TEST(Stoi, IdenticalSignalsGiveOne) {
  const auto x = synth_speech(16000, 6.0, 3);
  EXPECT_NEAR(stoi(x, x, 16000), 1.0, 1e-9);
}

TEST(Stoi, PureGainGivesOne) {
  const auto x = synth_speech(16000, 6.0, 4);
  std::vector<double> y = x;
  for (double& v : y) v *= 0.01;
  EXPECT_NEAR(stoi(x, y, 16000), 1.0, 1e-9);
}

TEST(Stoi, DecreasesWithAddedNoise) {
  const auto x = synth_speech(16000, 8.0, 5);
  double prev = 1.0;
  for (double snr : {20.0, 10.0, 0.0, -10.0}) {
    const double s = stoi(x, add_white_noise(x, snr, 17), 16000);
    EXPECT_LT(s, prev) << "SNR " << snr << " dB: STOI " << s << " not below " << prev;
    prev = s;
  }
  EXPECT_LT(prev, 0.7) << "STOI at -10 dB SNR";
}

TEST(Stoi, UnrelatedSignalScoresLow) {
  const auto x = synth_speech(16000, 8.0, 6);
  const auto y = synth_speech(16000, 8.0, 7);
  const double s = stoi(x, y, 16000);
  EXPECT_LT(std::abs(s), 0.25) << "STOI of two different utterances: " << s;
}

TEST(Stoi, WorksAt48kHz) {
  const auto x = synth_speech(48000, 5.0, 8);
  EXPECT_NEAR(stoi(x, x, 48000), 1.0, 1e-9);
  const double noisy = stoi(x, add_white_noise(x, 0.0, 3), 48000);
  EXPECT_LT(noisy, 0.95);
  EXPECT_GT(noisy, 0.3);
}

TEST(Stoi, TooShortGivesNan) {
  const auto x = synth_speech(16000, 0.2, 9);
  EXPECT_TRUE(std::isnan(stoi(x, x, 16000)));
}

// A stationary test signal so per-frame SNR equals the global SNR.
std::vector<double> stationary(double fs, double seconds, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> x(std::size_t(fs * seconds));
  double s1 = 0, s2 = 0;
  for (double& v : x) {  // coloured Gaussian noise (two-pole low-pass)
    const double y = g(rng) + 1.6 * s1 - 0.8 * s2;
    s2 = s1;
    s1 = y;
    v = y;
  }
  return x;
}

TEST(SegSnr, IdenticalAndGainAreAtTheClamp) {
  const auto x = synth_speech(16000, 4.0, 10);
  EXPECT_DOUBLE_EQ(segmental_snr_db(x, x, 16000), 35.0);
  std::vector<double> y = x;
  for (double& v : y) v *= 3.0;
  EXPECT_NEAR(segmental_snr_db(x, y, 16000), 35.0, 1e-9);
}

TEST(SegSnr, MatchesAddedNoiseOnStationarySignal) {
  const auto x = stationary(16000, 10.0, 11);
  for (double snr : {0.0, 5.0, 10.0, 20.0}) {
    const double s = segmental_snr_db(x, add_white_noise(x, snr, 12), 16000);
    EXPECT_NEAR(s, snr, 0.5) << "added " << snr << " dB";
  }
}

TEST(SegSnr, ClampsAtMinusTen) {
  const auto x = stationary(16000, 4.0, 13);
  EXPECT_NEAR(segmental_snr_db(x, add_white_noise(x, -30.0, 14), 16000), -10.0, 1e-9);
}

TEST(Lsd, ZeroForIdenticalAndGain) {
  const auto x = synth_speech(16000, 4.0, 15);
  EXPECT_NEAR(log_spectral_distance_db(x, x, 16000), 0.0, 1e-9);
  std::vector<double> y = x;
  for (double& v : y) v *= 0.2;
  EXPECT_NEAR(log_spectral_distance_db(x, y, 16000), 0.0, 1e-6);
}

TEST(Lsd, GrowsWithNoise) {
  const auto x = synth_speech(16000, 4.0, 16);
  const double a = log_spectral_distance_db(x, add_white_noise(x, 20.0, 1), 16000);
  const double b = log_spectral_distance_db(x, add_white_noise(x, 0.0, 1), 16000);
  EXPECT_GT(a, 0.5);
  EXPECT_GT(b, a + 3.0) << "LSD at 20 dB " << a << " dB, at 0 dB " << b << " dB";
}

TEST(Delay, FindsAKnownShift) {
  const auto x = synth_speech(16000, 3.0, 18);
  for (long d : {-25L, 0L, 37L}) {
    std::vector<double> y(x.size(), 0.0);
    for (std::size_t i = 0; i < x.size(); ++i) {
      const long j = long(i) - d;
      if (j >= 0 && j < long(x.size())) y[i] = x[std::size_t(j)];
    }
    EXPECT_EQ(estimate_delay_samples(x, add_white_noise(y, 10.0, 2), 200), d);
  }
}

}  // namespace
}  // namespace ldv::audio
