#include "ldv/audio/resampler.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>

namespace ldv::audio {
namespace {

double bessel_i0(double x) {
  double sum = 1.0, term = 1.0;
  for (int k = 1; k < 50; ++k) {
    term *= (x / (2.0 * k)) * (x / (2.0 * k));
    sum += term;
    if (term < 1e-12 * sum) break;
  }
  return sum;
}

}  // namespace

Resampler::Resampler(int in_rate_hz, int out_rate_hz, int half_taps, double cutoff_fraction)
    : in_rate_(in_rate_hz), out_rate_(out_rate_hz) {
  if (in_rate_hz <= 0 || out_rate_hz <= 0 || half_taps < 1)
    throw std::invalid_argument("Resampler: rates must be positive (got " +
                                std::to_string(in_rate_hz) + " -> " + std::to_string(out_rate_hz) +
                                ")");
  const int g = std::gcd(in_rate_hz, out_rate_hz);
  up_ = out_rate_hz / g;
  down_ = in_rate_hz / g;
  // Filter span: about 2 * half_taps samples of the slower side. The centre is put on a multiple
  // of down_ so the delay is a whole number of output samples (the offline form removes it
  // exactly).
  const double ratio = double(std::max(up_, down_)) / double(up_);
  const int half_len = int(std::ceil(half_taps * ratio * up_));  // in upsampled samples
  const int centre = down_ * int(std::ceil(double(half_len) / double(down_)));
  const int len = 2 * centre + 1;
  taps_per_phase_ = (len + up_ - 1) / up_;
  h_.assign(std::size_t(taps_per_phase_ * up_), 0.0);
  centre_ = centre;
  // Cutoff relative to the upsampled rate (in_rate * up).
  const double fc = 0.5 * cutoff_fraction / double(std::max(up_, down_));
  const double beta = 8.0;
  for (int k = 0; k < len; ++k) {
    const double t = double(k - centre);
    const double x = 2.0 * fc * t;
    const double sinc =
        std::abs(x) < 1e-12 ? 1.0 : std::sin(std::numbers::pi * x) / (std::numbers::pi * x);
    const double r = t / double(centre + 1);
    const double w = bessel_i0(beta * std::sqrt(std::max(0.0, 1.0 - r * r))) / bessel_i0(beta);
    h_[std::size_t(k)] = double(up_) * 2.0 * fc * sinc * w;
  }
  reset();
}

void Resampler::reset() {
  history_.assign(std::size_t(taps_per_phase_ - 1), 0.0);
  next_out_ = 0;
  inputs_seen_ = 0;
}

double Resampler::delay_out_samples() const {
  return double(centre_) / double(down_);
}

void Resampler::process(std::span<const double> in, std::vector<double>& out) {
  // history_ holds inputs with indices [inputs_seen_ - (taps-1), inputs_seen_ + in.size()).
  history_.insert(history_.end(), in.begin(), in.end());
  const long long base = inputs_seen_ - (taps_per_phase_ - 1);  // index of history_[0]
  inputs_seen_ += (long long)in.size();
  for (;;) {
    const long long pos = next_out_ * down_;  // position in the upsampled stream
    const long long n0 = pos / up_;           // newest input contributing
    const int phase = int(pos % up_);
    if (n0 >= inputs_seen_) break;
    double acc = 0.0;
    const double* hp = h_.data() + phase;
    const long long start = n0 - base;  // index in history_
    for (int j = 0; j < taps_per_phase_; ++j)
      acc += hp[std::size_t(j) * std::size_t(up_)] * history_[std::size_t(start - j)];
    out.push_back(acc);
    ++next_out_;
  }
  // Keep the last taps-1 inputs.
  const std::size_t keep = std::size_t(taps_per_phase_ - 1);
  history_.erase(history_.begin(), history_.end() - std::ptrdiff_t(keep));
}

std::vector<double> resample(std::span<const double> in, int in_rate_hz, int out_rate_hz) {
  if (in_rate_hz == out_rate_hz) return {in.begin(), in.end()};
  Resampler r(in_rate_hz, out_rate_hz);
  std::vector<double> out;
  out.reserve(std::size_t(double(in.size()) * out_rate_hz / in_rate_hz) + 64);
  r.process(in, out);
  const long long delay = std::llround(r.delay_out_samples());
  std::vector<double> pad(std::size_t(2 * delay * in_rate_hz / out_rate_hz + 64), 0.0);
  r.process(pad, out);
  const std::size_t n_out = std::size_t(double(in.size()) * out_rate_hz / in_rate_hz);
  std::vector<double> result(out.begin() + delay, out.begin() + delay + std::ptrdiff_t(n_out));
  return result;
}

}  // namespace ldv::audio
