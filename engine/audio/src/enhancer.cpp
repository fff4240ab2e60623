#include "ldv/audio/enhancer.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace ldv::audio {

bool EnhancerConfig::is_valid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "EnhancerConfig: " + m;
    return false;
  };
  if (frame_samples < 32 || !is_power_of_two(frame_samples))
    return fail("frame_samples must be a power of two >= 32 (got " + std::to_string(frame_samples) +
                ")");
  if (!(window_s > 0.1)) return fail("window_s must be > 0.1 s");
  if (subwindows < 2) return fail("subwindows must be >= 2");
  if (!(smoothing >= 0.0 && smoothing < 1.0)) return fail("smoothing must be in [0, 1)");
  if (!(dd_alpha >= 0.0 && dd_alpha < 1.0)) return fail("dd_alpha must be in [0, 1)");
  if (!(gain_floor_db <= 0.0)) return fail("gain_floor_db must be <= 0");
  if (!(noise_overestimate > 0.0)) return fail("noise_overestimate must be > 0");
  if (presence_gate) {
    if (!(gate_detect_low_hz > 0.0 && gate_detect_high_hz > gate_detect_low_hz))
      return fail("gate detection band must satisfy 0 < low < high");
    if (!(gate_snr_high_db > gate_snr_low_db))
      return fail("gate_snr_high_db must be > gate_snr_low_db");
    if (!(gate_depth_db <= 0.0)) return fail("gate_depth_db must be <= 0");
    if (!(gate_above_hz >= 0.0)) return fail("gate_above_hz must be >= 0");
    if (!(gate_release >= 0.0 && gate_release < 1.0)) return fail("gate_release must be in [0, 1)");
  }
  return true;
}

double expint_e1(double x) {
  if (x <= 0.0) return 1e300;
  if (x < 1.0) {
    // Series: E1(x) = -gamma - ln x - sum_{k>=1} (-x)^k / (k k!)
    double sum = 0.0, term = 1.0;
    for (int k = 1; k < 60; ++k) {
      term *= -x / double(k);
      const double add = term / double(k);
      sum += add;
      if (std::abs(add) < 1e-16) break;
    }
    return -0.57721566490153286 - std::log(x) - sum;
  }
  // Continued fraction (Lentz), converges well for x >= 1.
  double b = x + 1.0, c = 1e300, d = 1.0 / b, h = d;
  for (int i = 1; i < 200; ++i) {
    const double an = -double(i) * double(i);
    b += 2.0;
    d = 1.0 / (an * d + b);
    c = b + an / c;
    const double del = c * d;
    h *= del;
    if (std::abs(del - 1.0) < 1e-15) break;
  }
  return h * std::exp(-x);
}

SpeechEnhancer::SpeechEnhancer(EnhancerConfig config, double fs_hz)
    : config_(config),
      fs_(fs_hz),
      frame_(config.frame_samples),
      hop_(config.frame_samples / 2),
      fft_(config.frame_samples) {
  window_.resize(frame_);
  for (std::size_t i = 0; i < frame_; ++i)
    window_[i] =
        std::sqrt(0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * double(i) / double(frame_)));
  const double frames_per_s = fs_ / double(hop_);
  sub_frames_ = std::max(1, int(std::lround(config_.window_s * frames_per_s / config_.subwindows)));
  const double bin_hz = fs_ / double(frame_);
  band_lo_ = std::max<std::size_t>(1, std::size_t(std::ceil(100.0 / bin_hz)));
  band_hi_ = std::min<std::size_t>(frame_ / 2, std::size_t(std::floor(4000.0 / bin_hz)));
  if (band_hi_ < band_lo_) band_hi_ = band_lo_;
  detect_lo_ =
      std::max<std::size_t>(1, std::size_t(std::ceil(config_.gate_detect_low_hz / bin_hz)));
  detect_hi_ = std::min<std::size_t>(frame_ / 2,
                                     std::size_t(std::floor(config_.gate_detect_high_hz / bin_hz)));
  if (detect_hi_ < detect_lo_) detect_hi_ = detect_lo_;
  gate_from_ = std::size_t(std::ceil(config_.gate_above_hz / bin_hz));

  // Bias of the minimum tracker: run it on unit-mean exponential "periodograms" (what a bin of
  // stationary Gaussian noise gives) with a fixed seed and take mean / tracked minimum.
  {
    std::mt19937 rng(12345);
    std::exponential_distribution<double> expo(1.0);
    const int bins = 64;
    const int total = sub_frames_ * config_.subwindows * 6;
    double sum = 0.0;
    int count = 0;
    std::vector<double> sm(bins, 1.0), cur(bins, 1e300);
    std::vector<std::vector<double>> mins(std::size_t(config_.subwindows),
                                          std::vector<double>(bins, 1e300));
    int in_sub = 0, idx = 0, filled = 0;
    for (int f = 0; f < total; ++f) {
      for (int k = 0; k < bins; ++k) {
        sm[std::size_t(k)] =
            config_.smoothing * sm[std::size_t(k)] + (1.0 - config_.smoothing) * expo(rng);
        cur[std::size_t(k)] = std::min(cur[std::size_t(k)], sm[std::size_t(k)]);
      }
      if (++in_sub == sub_frames_) {
        mins[std::size_t(idx)] = cur;
        idx = (idx + 1) % config_.subwindows;
        filled = std::min(filled + 1, config_.subwindows);
        std::fill(cur.begin(), cur.end(), 1e300);
        in_sub = 0;
      }
      if (filled == config_.subwindows && f > total / 3) {
        for (int k = 0; k < bins; ++k) {
          double m = cur[std::size_t(k)];
          for (const auto& mv : mins) m = std::min(m, mv[std::size_t(k)]);
          sum += m;
          ++count;
        }
      }
    }
    bias_ = count > 0 ? double(count) / sum : 1.0;
  }
  reset();
}

void SpeechEnhancer::reset() {
  const std::size_t bins = frame_ / 2 + 1;
  in_buf_.assign(frame_, 0.0);
  in_fill_ = 0;
  ola_.assign(frame_, 0.0);
  out_ready_.clear();
  frame_buf_.assign(frame_, 0.0);
  spec_.assign(bins, {});
  power_.assign(bins, 0.0);
  smoothed_.assign(bins, 0.0);
  noise_.assign(bins, 0.0);
  prev_gain2_power_.assign(bins, 0.0);
  gain_.assign(bins, 1.0);
  sub_min_.assign(bins, 1e300);
  sub_mins_.assign(std::size_t(config_.subwindows), std::vector<double>(bins, 1e300));
  frames_in_sub_ = 0;
  sub_index_ = 0;
  subs_filled_ = 0;
  frames_ = 0;
  tracked_frames_ = 0;
  frame_snr_db_ = 0.0;
  snr_smoothed_db_ = 0.0;
  presence_ = 0.0;
  gate_ = 1.0;
}

void SpeechEnhancer::process(std::span<const double> in, std::vector<double>& out) {
  // in_buf_ is a sliding frame: its first half is the previous hop (zeros at the start), new
  // samples fill the second half; each full frame yields hop_ finished output samples. Output n
  // is input n - hop_; outputs leave in hop_-sized groups, so a call emits between 0 and
  // in.size() + hop_ - 1 samples.
  for (double x : in) {
    in_buf_[hop_ + in_fill_] = x;
    if (++in_fill_ == hop_) {
      process_frame();
      in_fill_ = 0;
    }
  }
  out.insert(out.end(), out_ready_.begin(), out_ready_.end());
  out_ready_.clear();
}

double SpeechEnhancer::track_min(std::size_t k, double p) {
  sub_min_[k] = std::min(sub_min_[k], p);
  double m = sub_min_[k];
  for (int s = 0; s < subs_filled_; ++s) m = std::min(m, sub_mins_[std::size_t(s)][k]);
  return m;
}

void SpeechEnhancer::process_frame() {
  const std::size_t bins = frame_ / 2 + 1;
  for (std::size_t i = 0; i < frame_; ++i) frame_buf_[i] = in_buf_[i] * window_[i];
  fft_.forward(frame_buf_.data(), spec_.data());
  const double a = config_.smoothing;
  const double xi_min = std::pow(10.0, config_.xi_min_db / 10.0);
  const double g_min = std::pow(10.0, config_.gain_floor_db / 20.0);
  double speech = 0.0, noise = 0.0;
  // A frame that is partly digital silence (exact zeros: the stream's start behind the repair
  // stages' look-ahead, a zero-filled gap of lost samples) says nothing about the noise floor: if
  // it entered the minimum search, the noise estimate would sit near zero for a whole window and
  // the enhancer would pass everything meanwhile. Such frames keep the previous estimate. A real
  // band-passed signal is never exactly 0.0.
  std::size_t zeros = 0;
  for (std::size_t i = 0; i < frame_; ++i) zeros += in_buf_[i] == 0.0 ? 1 : 0;
  const bool padding = zeros * 16 > frame_;
  for (std::size_t k = 0; k < bins; ++k) {
    const double p = std::norm(spec_[k]);
    power_[k] = p;
    if (!padding) {
      smoothed_[k] = tracked_frames_ == 0 ? p : a * smoothed_[k] + (1.0 - a) * p;
      const double mn = track_min(k, smoothed_[k]);
      noise_[k] = std::max(1e-300, bias_ * mn * config_.noise_overestimate);
    }
    noise_[k] = std::max(1e-300, noise_[k]);
    const double gamma = p / noise_[k];
    const double ml = std::max(gamma - 1.0, 0.0);
    double xi = frames_ == 0 ? ml
                             : config_.dd_alpha * prev_gain2_power_[k] / noise_[k] +
                                   (1.0 - config_.dd_alpha) * ml;
    xi = std::max(xi, xi_min);
    double g = xi / (1.0 + xi);
    if (config_.rule == GainRule::log_mmse) {
      const double v = std::min(g * gamma, 500.0);
      g *= std::exp(0.5 * expint_e1(std::max(v, 1e-12)));
      g = std::min(g, 1.0);
    }
    g = std::max(g, g_min);
    gain_[k] = g;
    prev_gain2_power_[k] = g * g * p;
    spec_[k] *= g;
    if (k >= band_lo_ && k <= band_hi_) {
      speech += std::max(p - noise_[k], 0.0);
      noise += noise_[k];
    }
  }
  if (config_.presence_gate) {
    // Frame SNR in the detection band -> speech presence 0..1 (linear in dB), opening at once and
    // closing with smoothing; the gate scales the bins from gate_from_ up.
    double sp = 0.0, nn = 0.0;
    for (std::size_t k = detect_lo_; k <= detect_hi_; ++k) {
      sp += std::max(power_[k] - noise_[k], 0.0);
      nn += noise_[k];
    }
    const double snr_db = 10.0 * std::log10((sp + 1e-300) / (nn + 1e-300));
    const double v = std::clamp(
        (snr_db - config_.gate_snr_low_db) / (config_.gate_snr_high_db - config_.gate_snr_low_db),
        0.0, 1.0);
    presence_ =
        v >= presence_ ? v : config_.gate_release * presence_ + (1.0 - config_.gate_release) * v;
    gate_ = std::pow(10.0, config_.gate_depth_db * (1.0 - presence_) / 20.0);
    for (std::size_t k = gate_from_; k < bins; ++k) {
      spec_[k] *= gate_;
      gain_[k] *= gate_;
    }
  }
  frame_snr_db_ = 10.0 * std::log10((speech + 1e-300) / (noise + 1e-300));
  frame_snr_db_ = std::clamp(frame_snr_db_, -30.0, 60.0);
  snr_smoothed_db_ = frames_ == 0 ? frame_snr_db_ : 0.95 * snr_smoothed_db_ + 0.05 * frame_snr_db_;
  // Sub-window bookkeeping of the minimum search.
  if (!padding) ++tracked_frames_;
  if (!padding && ++frames_in_sub_ == sub_frames_) {
    sub_mins_[std::size_t(sub_index_)] = sub_min_;
    sub_index_ = (sub_index_ + 1) % config_.subwindows;
    subs_filled_ = std::min(subs_filled_ + 1, config_.subwindows);
    std::fill(sub_min_.begin(), sub_min_.end(), 1e300);
    frames_in_sub_ = 0;
  }
  ++frames_;

  fft_.inverse(spec_.data(), frame_buf_.data());
  for (std::size_t i = 0; i < frame_; ++i) ola_[i] += frame_buf_[i] * window_[i];
  out_ready_.insert(out_ready_.end(), ola_.begin(), ola_.begin() + std::ptrdiff_t(hop_));
  std::copy(ola_.begin() + std::ptrdiff_t(hop_), ola_.end(), ola_.begin());
  std::fill(ola_.begin() + std::ptrdiff_t(frame_ - hop_), ola_.end(), 0.0);
  // Slide the input frame by one hop.
  std::copy(in_buf_.begin() + std::ptrdiff_t(hop_), in_buf_.end(), in_buf_.begin());
}

}  // namespace ldv::audio
