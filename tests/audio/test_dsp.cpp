#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "ldv/audio/biquad.h"
#include "ldv/audio/enhancer.h"
#include "ldv/audio/fft.h"
#include "ldv/audio/quality.h"
#include "ldv/audio/resampler.h"
#include "ldv/audio/spike_repair.h"
#include "synth_speech.h"

namespace ldv::audio {
namespace {

using test::add_white_noise;
using test::rms;
using test::synth_speech;

std::vector<double> sine(double f, double fs, std::size_t n, double amp = 1.0) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i)
    x[i] = amp * std::sin(2.0 * std::numbers::pi * f * double(i) / fs);
  return x;
}

TEST(Fft, MatchesDirectDftAndInverts) {
  const std::size_t n = 64;
  std::mt19937 rng(1);
  std::normal_distribution<double> g;
  std::vector<double> x(n), back(n);
  for (double& v : x) v = g(rng);
  RealFft fft(n);
  std::vector<std::complex<double>> s(fft.bins());
  fft.forward(x.data(), s.data());
  for (std::size_t k = 0; k < fft.bins(); ++k) {
    std::complex<double> d = 0.0;
    for (std::size_t t = 0; t < n; ++t)
      d += x[t] * std::polar(1.0, -2.0 * std::numbers::pi * double(k * t) / double(n));
    EXPECT_NEAR(std::abs(s[k] - d), 0.0, 1e-9) << "bin " << k;
  }
  fft.inverse(s.data(), back.data());
  for (std::size_t t = 0; t < n; ++t) EXPECT_NEAR(back[t], x[t], 1e-12);
  EXPECT_THROW(RealFft(48), std::invalid_argument);
}

TEST(Resampler, KeepsAmplitudeAndTime) {
  const auto x = sine(440.0, 48000, 48000);
  const auto y = resample(x, 48000, 16000);
  ASSERT_EQ(y.size(), 16000u);
  const auto ref = sine(440.0, 16000, 16000);
  double err = 0.0;
  for (std::size_t i = 200; i < 15800; ++i) err = std::max(err, std::abs(y[i] - ref[i]));
  EXPECT_LT(err, 2e-3) << "48k -> 16k sine error";
  const auto z = resample(ref, 16000, 48000);
  ASSERT_EQ(z.size(), 48000u);
  err = 0.0;
  for (std::size_t i = 600; i < 47400; ++i) err = std::max(err, std::abs(z[i] - x[i]));
  EXPECT_LT(err, 2e-3) << "16k -> 48k sine error";
}

TEST(Resampler, RejectsAliases) {
  // 12 kHz at 48 kHz would alias to 4 kHz at 16 kHz without the anti-alias filter.
  const auto y = resample(sine(12000.0, 48000, 48000), 48000, 16000);
  const double r = rms({y.begin() + 500, y.end() - 500});
  EXPECT_LT(20.0 * std::log10(r / std::sqrt(0.5)), -60.0);
}

TEST(Resampler, StreamingEqualsBlockSizes) {
  const auto x = synth_speech(48000, 0.5, 2);
  Resampler a(48000, 16000), b(48000, 16000);
  std::vector<double> ya, yb;
  a.process(x, ya);
  for (std::size_t i = 0; i < x.size(); i += 333)
    b.process(std::span<const double>(x).subspan(i, std::min<std::size_t>(333, x.size() - i)), yb);
  ASSERT_EQ(ya.size(), yb.size());
  for (std::size_t i = 0; i < ya.size(); ++i) ASSERT_NEAR(ya[i], yb[i], 1e-12) << i;
}

TEST(Bandpass, ResponseAtEdgesPassAndStop) {
  const double fs = 16000;
  const BiquadCascade bp = butterworth_bandpass(4, 100.0, 4000.0, fs);
  EXPECT_NEAR(bp.magnitude_db(100.0, fs), -3.0, 0.2);
  EXPECT_NEAR(bp.magnitude_db(4000.0, fs), -3.0, 0.2);
  EXPECT_NEAR(bp.magnitude_db(1000.0, fs), 0.0, 0.1);
  EXPECT_LT(bp.magnitude_db(25.0, fs), -45.0);  // 4th order: -24 dB/octave, 2 octaves
  EXPECT_LT(bp.magnitude_db(7000.0, fs), -20.0);
  // The time-domain filter does what the response says.
  BiquadCascade run = bp;
  auto x = sine(300.0, fs, 16000);
  run.process(x);
  const double measured_db = 20.0 * std::log10(rms({x.begin() + 8000, x.end()}) / std::sqrt(0.5));
  EXPECT_NEAR(measured_db, bp.magnitude_db(300.0, fs), 0.05);
}

// Spikes of 1 to 6 samples, far above the signal, at known places.
struct Spiky {
  std::vector<double> clean, spiky;
  std::vector<std::size_t> where;
};
Spiky make_spiky(double fs, double seconds, std::uint32_t seed) {
  Spiky s;
  s.clean = add_white_noise(synth_speech(fs, seconds, seed), 20.0, seed + 1);
  s.spiky = s.clean;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> len(1, 6);
  for (std::size_t i = 1000; i + 100 < s.spiky.size(); i += 4801) {
    const int l = len(rng);
    const double amp = (i % 2 ? 1.0 : -1.0) * 40.0;
    for (int k = 0; k < l; ++k) s.spiky[i + std::size_t(k)] += amp * (k == 0 ? 0.6 : 1.0);
    s.where.push_back(i);
  }
  return s;
}

TEST(SpikeRepair, RemovesSpikesBeforeSpectralSteps) {
  const double fs = 48000;
  const Spiky s = make_spiky(fs, 4.0, 21);
  SpikeRepair rep;
  std::vector<double> out;
  for (std::size_t i = 0; i < s.spiky.size(); i += 480)
    rep.process(
        std::span<const double>(s.spiky).subspan(i, std::min<std::size_t>(480, s.spiky.size() - i)),
        out);
  ASSERT_EQ(out.size(), s.spiky.size());
  const std::size_t d = rep.latency_samples();
  EXPECT_EQ(rep.stats().spikes, s.where.size()) << "false " << rep.stats().spikes;
  // Residual error around each spike is at the level of the signal, not of the spike.
  double worst = 0.0;
  for (std::size_t w : s.where)
    for (std::size_t k = w; k < w + 8; ++k)
      worst = std::max(worst, std::abs(out[k + d] - s.clean[k]));
  EXPECT_LT(worst, 3.0) << "largest error near a repaired spike (signal RMS 1, spike 40)";
  // Away from spikes, the signal passes unchanged.
  double off = 0.0;
  for (std::size_t k = 100; k < 900; ++k) off = std::max(off, std::abs(out[k + d] - s.clean[k]));
  EXPECT_EQ(off, 0.0);
}

TEST(SpikeRepair, LeavesCleanSpeechAlone) {
  const auto x = add_white_noise(synth_speech(48000, 4.0, 22), 30.0, 3);
  SpikeRepair rep;
  std::vector<double> out;
  rep.process(x, out);
  // The synthetic voice is harsher than a real one (ideal glottal impulses, white fricatives at
  // 48 kHz), so rare false repairs are tolerated as long as they change nothing audible.
  EXPECT_LE(rep.stats().spikes, 8u) << "false detections on spike-free speech (4 s)";
  const std::size_t d = rep.latency_samples();
  std::vector<double> a(x.begin(), x.end() - std::ptrdiff_t(d)),
      b(out.begin() + std::ptrdiff_t(d), out.end());
  double e = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) e += (a[i] - b[i]) * (a[i] - b[i]);
  const double change_db = 10.0 * std::log10(e / (rms(a) * rms(a) * double(a.size())) + 1e-300);
  EXPECT_LT(change_db, -40.0) << "energy changed by false repairs relative to the signal";
}

TEST(SpikeRepair, StepIsNotInterpolatedAway) {
  // A dropout: the signal falls to zero and stays there for 10 ms.
  auto x = add_white_noise(sine(300.0, 48000, 9600, 0.01), 40.0, 4);
  for (double& v : x) v += 1.0;  // offset so the step is large
  for (std::size_t i = 4800; i < 5280; ++i) x[i] = 0.0;
  SpikeRepair rep;
  std::vector<double> out;
  rep.process(x, out);
  EXPECT_GE(rep.stats().steps, 1u);
  EXPECT_NEAR(out[5000 + rep.latency_samples()], 0.0, 1e-12);
}

TEST(Enhancer, SuppressesStationaryNoiseAndKeepsSpeech) {
  const double fs = 16000;
  const auto x = synth_speech(fs, 10.0, 30);
  const auto y = add_white_noise(x, 5.0, 31);
  SpeechEnhancer enh({}, fs);
  std::vector<double> out;
  for (std::size_t i = 0; i < y.size(); i += 160)
    enh.process(std::span<const double>(y).subspan(i, 160), out);
  const std::size_t d = enh.latency_samples();
  ASSERT_GE(out.size() + d, y.size());
  std::vector<double> aligned(out.begin() + std::ptrdiff_t(d), out.end());
  std::vector<double> ref(x.begin(), x.begin() + std::ptrdiff_t(aligned.size()));
  std::vector<double> noisy(y.begin(), y.begin() + std::ptrdiff_t(aligned.size()));
  const double s_noisy = stoi(ref, noisy, fs), s_enh = stoi(ref, aligned, fs);
  const double q_noisy = segmental_snr_db(ref, noisy, fs),
               q_enh = segmental_snr_db(ref, aligned, fs);
  EXPECT_GT(q_enh, q_noisy + 3.0) << "segSNR noisy " << q_noisy << " enhanced " << q_enh;
  EXPECT_GT(s_enh, s_noisy - 0.01) << "STOI noisy " << s_noisy << " enhanced " << s_enh;
  EXPECT_EQ(
      estimate_delay_samples(ref, {out.begin(), out.begin() + std::ptrdiff_t(ref.size())}, 400),
      long(d));
}

TEST(Enhancer, NoiseEstimateTracksTheFloor) {
  const double fs = 16000;
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 0.1);
  std::vector<double> noise(std::size_t(fs * 4));
  for (double& v : noise) v = g(rng);
  SpeechEnhancer enh({}, fs);
  std::vector<double> out;
  enh.process(noise, out);
  // White noise of variance s^2 through a sqrt-Hann window (sum w^2 = N/2): E|X|^2 = s^2 N / 2.
  const double expected = 0.01 * 256 / 2.0;
  double mean = 0.0;
  for (std::size_t k = 10; k < 120; ++k) mean += enh.noise_power()[k];
  mean /= 110.0;
  EXPECT_NEAR(10.0 * std::log10(mean / expected), 0.0, 1.5) << "noise estimate vs true power";
  EXPECT_LT(rms({out.end() - 16000, out.end()}), 0.1 * 0.3) << "noise-only output not attenuated";
}

TEST(ExpInt, KnownValues) {
  EXPECT_NEAR(expint_e1(0.1), 1.8229239584, 1e-8);
  EXPECT_NEAR(expint_e1(1.0), 0.2193839344, 1e-9);
  EXPECT_NEAR(expint_e1(5.0), 0.001148295591, 1e-11);
}

}  // namespace
}  // namespace ldv::audio
