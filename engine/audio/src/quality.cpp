#include "ldv/audio/quality.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <vector>

#include "ldv/audio/fft.h"
#include "ldv/audio/resampler.h"

namespace ldv::audio {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// MATLAB's hanning(n) (= numpy.hanning(n + 2)[1:-1]): no zero end points.
std::vector<double> matlab_hanning(std::size_t n) {
  std::vector<double> w(n);
  for (std::size_t i = 0; i < n; ++i)
    w[i] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * double(i + 1) / double(n + 1));
  return w;
}

std::size_t next_pow2(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

std::vector<double> to_rate(std::span<const double> x, double fs_hz, int target_hz) {
  const int fs = int(std::lround(fs_hz));
  if (fs == target_hz) return {x.begin(), x.end()};
  return resample(x, fs, target_hz);
}

}  // namespace

double stoi(std::span<const double> clean_in, std::span<const double> degraded_in, double fs_hz) {
  constexpr int kFs = 10000;
  constexpr std::size_t kFrame = 256, kHop = 128, kFft = 512, kBands = 15, kSeg = 30;
  constexpr double kMinFreq = 150.0, kBeta = -15.0, kDynRange = 40.0;
  const std::size_t n0 = std::min(clean_in.size(), degraded_in.size());
  std::vector<double> x = to_rate(clean_in.first(n0), fs_hz, kFs);
  std::vector<double> y = to_rate(degraded_in.first(n0), fs_hz, kFs);
  const std::vector<double> w = matlab_hanning(kFrame);

  // Silent-frame removal on the clean signal's frame energies, then overlap-add of what is kept.
  std::vector<std::size_t> starts;
  for (std::size_t i = 0; i + kFrame < x.size(); i += kHop) starts.push_back(i);
  if (starts.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> energy_db(starts.size());
  double max_db = -1e300;
  for (std::size_t f = 0; f < starts.size(); ++f) {
    double e = 0.0;
    for (std::size_t i = 0; i < kFrame; ++i) {
      const double v = w[i] * x[starts[f] + i];
      e += v * v;
    }
    energy_db[f] = 20.0 * std::log10(std::sqrt(e) + kEps);
    max_db = std::max(max_db, energy_db[f]);
  }
  std::vector<std::size_t> kept;
  for (std::size_t f = 0; f < starts.size(); ++f)
    if (max_db - kDynRange - energy_db[f] < 0.0) kept.push_back(starts[f]);
  const std::size_t sil_len = (kept.size() - 1) * kHop + kFrame;
  std::vector<double> xs(sil_len, 0.0), ys(sil_len, 0.0);
  for (std::size_t f = 0; f < kept.size(); ++f)
    for (std::size_t i = 0; i < kFrame; ++i) {
      xs[f * kHop + i] += w[i] * x[kept[f] + i];
      ys[f * kHop + i] += w[i] * y[kept[f] + i];
    }

  // One-third octave band matrix over the 257 bins of a 512-point FFT at 10 kHz.
  const std::size_t bins = kFft / 2 + 1;
  std::vector<std::size_t> band_lo(kBands), band_hi(kBands);
  for (std::size_t b = 0; b < kBands; ++b) {
    const double fl = kMinFreq * std::pow(2.0, (2.0 * double(b) - 1.0) / 6.0);
    const double fh = kMinFreq * std::pow(2.0, (2.0 * double(b) + 1.0) / 6.0);
    auto nearest = [&](double f) {
      std::size_t best = 0;
      double bd = 1e300;
      for (std::size_t k = 0; k < bins; ++k) {
        const double d = std::abs(double(k) * kFs / double(kFft) - f);
        if (d < bd) bd = d, best = k;
      }
      return best;
    };
    band_lo[b] = nearest(fl);
    band_hi[b] = nearest(fh);  // exclusive, as in the reference (obm[i, fl:fh] = 1)
  }

  // STFT and band envelopes (bands x frames).
  RealFft fft(kFft);
  std::vector<double> buf(kFft, 0.0);
  std::vector<std::complex<double>> spec(bins);
  std::vector<std::vector<double>> xt(kBands), yt(kBands);
  auto envelopes = [&](const std::vector<double>& s, std::vector<std::vector<double>>& tob) {
    for (std::size_t i = 0; i + kFrame < s.size(); i += kHop) {
      std::fill(buf.begin(), buf.end(), 0.0);
      for (std::size_t j = 0; j < kFrame; ++j) buf[j] = w[j] * s[i + j];
      fft.forward(buf.data(), spec.data());
      for (std::size_t b = 0; b < kBands; ++b) {
        double p = 0.0;
        for (std::size_t k = band_lo[b]; k < band_hi[b]; ++k) p += std::norm(spec[k]);
        tob[b].push_back(std::sqrt(p));
      }
    }
  };
  envelopes(xs, xt);
  envelopes(ys, yt);
  const std::size_t frames = xt[0].size();
  if (frames < kSeg) return std::numeric_limits<double>::quiet_NaN();

  const double clip = std::pow(10.0, -kBeta / 20.0);
  double sum = 0.0;
  std::size_t count = 0;
  std::vector<double> xv(kSeg), yv(kSeg);
  for (std::size_t m = kSeg; m <= frames; ++m) {
    for (std::size_t b = 0; b < kBands; ++b) {
      double nx = 0.0, ny = 0.0;
      for (std::size_t t = 0; t < kSeg; ++t) {
        xv[t] = xt[b][m - kSeg + t];
        yv[t] = yt[b][m - kSeg + t];
        nx += xv[t] * xv[t];
        ny += yv[t] * yv[t];
      }
      const double alpha = std::sqrt(nx) / (std::sqrt(ny) + kEps);
      double mx = 0.0, my = 0.0;
      for (std::size_t t = 0; t < kSeg; ++t) {
        yv[t] = std::min(yv[t] * alpha, xv[t] * (1.0 + clip));
        mx += xv[t];
        my += yv[t];
      }
      mx /= double(kSeg);
      my /= double(kSeg);
      double sxy = 0.0, sxx = 0.0, syy = 0.0;
      for (std::size_t t = 0; t < kSeg; ++t) {
        const double a = xv[t] - mx, c = yv[t] - my;
        sxy += a * c;
        sxx += a * a;
        syy += c * c;
      }
      sum += sxy / ((std::sqrt(sxx) + kEps) * (std::sqrt(syy) + kEps));
      ++count;
    }
  }
  return sum / double(count);
}

double segmental_snr_db(std::span<const double> clean, std::span<const double> degraded,
                        double fs_hz, const SegSnrOptions& options) {
  const std::size_t n = std::min(clean.size(), degraded.size());
  const std::size_t len =
      std::max<std::size_t>(1, std::size_t(std::lround(options.frame_s * fs_hz)));
  double a = 1.0;
  if (options.gain_match) {
    double xy = 0.0, xx = 0.0;
    for (std::size_t i = 0; i < n; ++i) xy += clean[i] * degraded[i], xx += clean[i] * clean[i];
    a = xx > 0.0 ? xy / xx : 1.0;
  }
  std::vector<double> sig, err;
  for (std::size_t s = 0; s + len <= n; s += len) {
    double ps = 0.0, pe = 0.0;
    for (std::size_t i = s; i < s + len; ++i) {
      const double ref = a * clean[i];
      ps += ref * ref;
      pe += (degraded[i] - ref) * (degraded[i] - ref);
    }
    sig.push_back(ps);
    err.push_back(pe);
  }
  if (sig.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double max_p = *std::max_element(sig.begin(), sig.end());
  const double keep_above =
      options.skip_silent_db > 0.0 ? max_p * std::pow(10.0, -options.skip_silent_db / 10.0) : -1.0;
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t f = 0; f < sig.size(); ++f) {
    if (sig[f] < keep_above) continue;
    const double snr = 10.0 * std::log10((sig[f] + 1e-300) / (err[f] + 1e-300));
    sum += std::clamp(snr, options.min_db, options.max_db);
    ++count;
  }
  return count ? sum / double(count) : std::numeric_limits<double>::quiet_NaN();
}

double log_spectral_distance_db(std::span<const double> clean, std::span<const double> degraded,
                                double fs_hz, double skip_silent_db) {
  const std::size_t n = std::min(clean.size(), degraded.size());
  double xy = 0.0, yy = 0.0;
  for (std::size_t i = 0; i < n; ++i) xy += clean[i] * degraded[i], yy += degraded[i] * degraded[i];
  const double g = yy > 0.0 ? xy / yy : 1.0;
  const std::size_t frame = next_pow2(std::size_t(std::lround(0.032 * fs_hz)));
  const std::size_t hop = frame / 2;
  const std::size_t bins = frame / 2 + 1;
  std::vector<double> w(frame);
  for (std::size_t i = 0; i < frame; ++i)
    w[i] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * double(i) / double(frame));
  RealFft fft(frame);
  std::vector<double> bx(frame), by(frame);
  std::vector<std::complex<double>> sx(bins), sy(bins);
  std::vector<std::vector<double>> px, py;
  std::vector<double> energy;
  double peak = 0.0;
  for (std::size_t s = 0; s + frame <= n; s += hop) {
    for (std::size_t i = 0; i < frame; ++i) {
      bx[i] = w[i] * clean[s + i];
      by[i] = w[i] * g * degraded[s + i];
    }
    fft.forward(bx.data(), sx.data());
    fft.forward(by.data(), sy.data());
    std::vector<double> a(bins), b(bins);
    double e = 0.0;
    for (std::size_t k = 0; k < bins; ++k) {
      a[k] = std::norm(sx[k]);
      b[k] = std::norm(sy[k]);
      e += a[k];
      peak = std::max(peak, a[k]);
    }
    px.push_back(std::move(a));
    py.push_back(std::move(b));
    energy.push_back(e);
  }
  if (px.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double max_e = *std::max_element(energy.begin(), energy.end());
  const double keep = skip_silent_db > 0.0 ? max_e * std::pow(10.0, -skip_silent_db / 10.0) : -1.0;
  const double floor = std::max(peak * 1e-8, 1e-300);
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t f = 0; f < px.size(); ++f) {
    if (energy[f] < keep) continue;
    double acc = 0.0;
    for (std::size_t k = 0; k < bins; ++k) {
      const double d = 10.0 * std::log10((px[f][k] + floor) / (py[f][k] + floor));
      acc += d * d;
    }
    sum += std::sqrt(acc / double(bins));
    ++count;
  }
  return count ? sum / double(count) : std::numeric_limits<double>::quiet_NaN();
}

long estimate_delay_samples(std::span<const double> clean, std::span<const double> degraded,
                            long max_lag) {
  const std::size_t n = next_pow2(clean.size() + degraded.size() + 1);
  RealFft fft(n);
  std::vector<double> a(n, 0.0), b(n, 0.0);
  std::copy(clean.begin(), clean.end(), a.begin());
  std::copy(degraded.begin(), degraded.end(), b.begin());
  std::vector<std::complex<double>> sa(n / 2 + 1), sb(n / 2 + 1);
  fft.forward(a.data(), sa.data());
  fft.forward(b.data(), sb.data());
  for (std::size_t k = 0; k < sa.size(); ++k) sa[k] = sb[k] * std::conj(sa[k]);
  fft.inverse(sa.data(), a.data());  // a[d] = sum_n degraded[n] clean[n - d] (circular)
  long best = 0;
  double best_v = -1e300;
  for (long d = -max_lag; d <= max_lag; ++d) {
    const std::size_t idx = d >= 0 ? std::size_t(d) : n - std::size_t(-d);
    if (a[idx] > best_v) best_v = a[idx], best = d;
  }
  return best;
}

}  // namespace ldv::audio
