#include "ldv/audio/biquad.h"

#include <cmath>
#include <numbers>

namespace ldv::audio {

std::complex<double> BiquadCoefficients::response(double f_hz, double fs_hz) const {
  const std::complex<double> z1 = std::polar(1.0, -2.0 * std::numbers::pi * f_hz / fs_hz);
  const std::complex<double> z2 = z1 * z1;
  return (b0 + b1 * z1 + b2 * z2) / (1.0 + a1 * z1 + a2 * z2);
}

BiquadCascade::BiquadCascade(std::vector<BiquadCoefficients> sections)
    : sections_(std::move(sections)), z1_(sections_.size(), 0.0), z2_(sections_.size(), 0.0) {}

void BiquadCascade::append(const BiquadCascade& other) {
  sections_.insert(sections_.end(), other.sections_.begin(), other.sections_.end());
  z1_.assign(sections_.size(), 0.0);
  z2_.assign(sections_.size(), 0.0);
}

double BiquadCascade::process(double x) {
  for (std::size_t i = 0; i < sections_.size(); ++i) {
    const BiquadCoefficients& c = sections_[i];
    const double y = c.b0 * x + z1_[i];
    z1_[i] = c.b1 * x - c.a1 * y + z2_[i];
    z2_[i] = c.b2 * x - c.a2 * y;
    x = y;
  }
  return x;
}

void BiquadCascade::process(std::span<double> samples) {
  for (double& s : samples) s = process(s);
}

void BiquadCascade::reset() {
  z1_.assign(sections_.size(), 0.0);
  z2_.assign(sections_.size(), 0.0);
}

std::complex<double> BiquadCascade::response(double f_hz, double fs_hz) const {
  std::complex<double> h = 1.0;
  for (const auto& s : sections_) h *= s.response(f_hz, fs_hz);
  return h;
}

double BiquadCascade::magnitude_db(double f_hz, double fs_hz) const {
  return 20.0 * std::log10(std::abs(response(f_hz, fs_hz)) + 1e-300);
}

namespace {

// Q of each second-order section of a Butterworth filter of order n (n even).
std::vector<double> butterworth_q(int n) {
  std::vector<double> q;
  for (int k = 0; k < n / 2; ++k) {
    const double theta = std::numbers::pi * double(2 * k + 1) / double(2 * n);
    q.push_back(1.0 / (2.0 * std::sin(theta)));
  }
  return q;
}

}  // namespace

BiquadCascade butterworth_lowpass(int order, double cutoff_hz, double fs_hz) {
  const int n = order + (order % 2);
  const double k = std::tan(std::numbers::pi * cutoff_hz / fs_hz);
  std::vector<BiquadCoefficients> s;
  for (double q : butterworth_q(n)) {
    const double norm = 1.0 / (1.0 + k / q + k * k);
    BiquadCoefficients c;
    c.b0 = k * k * norm;
    c.b1 = 2.0 * c.b0;
    c.b2 = c.b0;
    c.a1 = 2.0 * (k * k - 1.0) * norm;
    c.a2 = (1.0 - k / q + k * k) * norm;
    s.push_back(c);
  }
  return BiquadCascade(std::move(s));
}

BiquadCascade butterworth_highpass(int order, double cutoff_hz, double fs_hz) {
  const int n = order + (order % 2);
  const double k = std::tan(std::numbers::pi * cutoff_hz / fs_hz);
  std::vector<BiquadCoefficients> s;
  for (double q : butterworth_q(n)) {
    const double norm = 1.0 / (1.0 + k / q + k * k);
    BiquadCoefficients c;
    c.b0 = norm;
    c.b1 = -2.0 * norm;
    c.b2 = norm;
    c.a1 = 2.0 * (k * k - 1.0) * norm;
    c.a2 = (1.0 - k / q + k * k) * norm;
    s.push_back(c);
  }
  return BiquadCascade(std::move(s));
}

BiquadCascade butterworth_bandpass(int order, double low_hz, double high_hz, double fs_hz) {
  BiquadCascade c = butterworth_highpass(order, low_hz, fs_hz);
  c.append(butterworth_lowpass(order, high_hz, fs_hz));
  return c;
}

}  // namespace ldv::audio
