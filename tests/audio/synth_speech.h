#pragma once
// Speech-like test signals synthesised in the test (no recordings needed): a glottal pulse train
// with a wandering pitch through three formant resonators whose frequencies change every syllable,
// syllabic amplitude modulation, fricative noise bursts and pauses. Deterministic per seed.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

namespace ldv::audio::test {

inline std::vector<double> synth_speech(double fs, double seconds, std::uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  const std::size_t n = std::size_t(seconds * fs);
  std::vector<double> out(n, 0.0);
  // Vowel formants (Hz).
  const double formants[][3] = {{730, 1090, 2440}, {270, 2290, 3010}, {300, 870, 2240},
                                {530, 1840, 2480}, {570, 840, 2410},  {440, 1020, 2240}};
  double f1 = 500, f2 = 1500, f3 = 2500, t1 = f1, t2 = f2, t3 = f3;
  double phase = 0.0;
  double y1[3][2] = {{0, 0}, {0, 0}, {0, 0}};
  std::size_t syl_left = 0;
  double syl_len = 1.0, syl_pos = 0.0;
  bool voiced = true, pause = false;
  double f0 = 120.0 + 60.0 * u(rng);
  for (std::size_t i = 0; i < n; ++i) {
    if (syl_left == 0) {
      syl_len = (0.12 + 0.2 * u(rng)) * fs;
      syl_left = std::size_t(syl_len);
      syl_pos = 0.0;
      pause = u(rng) < 0.15;
      voiced = u(rng) < 0.8;
      const auto& f = formants[std::size_t(u(rng) * 6) % 6];
      t1 = f[0], t2 = f[1], t3 = f[2];
      f0 = std::clamp(f0 + 30.0 * (u(rng) - 0.5), 90.0, 220.0);
    }
    --syl_left;
    syl_pos += 1.0;
    f1 += 0.002 * (t1 - f1), f2 += 0.002 * (t2 - f2), f3 += 0.002 * (t3 - f3);
    const double env = pause ? 0.0 : std::pow(std::sin(std::numbers::pi * syl_pos / syl_len), 2.0);
    double src;
    if (voiced) {
      phase += f0 / fs;
      src = 0.0;
      if (phase >= 1.0) {
        phase -= 1.0;
        src = 1.0;
      }
      src += 0.02 * g(rng);
    } else {
      src = 0.3 * g(rng);
    }
    double acc = 0.0;
    const double fr[3] = {f1, f2, f3};
    const double amp[3] = {1.0, 0.5, 0.25};
    for (int k = 0; k < 3; ++k) {
      const double bw = 80.0 + 40.0 * k;
      const double r = std::exp(-std::numbers::pi * bw / fs);
      const double c = 2.0 * r * std::cos(2.0 * std::numbers::pi * fr[k] / fs);
      const double y = (1.0 - r) * src + c * y1[k][0] - r * r * y1[k][1];
      y1[k][1] = y1[k][0];
      y1[k][0] = y;
      acc += amp[k] * y;
    }
    out[i] = env * acc;
  }
  // Normalise to unit RMS over the active part.
  double e = 0.0;
  for (double v : out) e += v * v;
  const double rms = std::sqrt(e / double(n));
  for (double& v : out) v /= (rms + 1e-300);
  return out;
}

inline double rms(const std::vector<double>& x) {
  double e = 0.0;
  for (double v : x) e += v * v;
  return std::sqrt(e / double(std::max<std::size_t>(1, x.size())));
}

// x + white Gaussian noise at the given global SNR (dB).
inline std::vector<double> add_white_noise(const std::vector<double>& x, double snr_db,
                                           std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const double sigma = rms(x) * std::pow(10.0, -snr_db / 20.0);
  std::vector<double> y = x;
  for (double& v : y) v += sigma * g(rng);
  return y;
}

}  // namespace ldv::audio::test
