#include "ldv/audio/fft.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ldv::audio {

bool is_power_of_two(std::size_t n) {
  return n >= 1 && (n & (n - 1)) == 0;
}

RealFft::RealFft(std::size_t n) : n_(n), twiddle_(n / 2), bitrev_(n), work_(n) {
  if (n < 2 || !is_power_of_two(n))
    throw std::invalid_argument("RealFft: size " + std::to_string(n) + " is not a power of two");
  for (std::size_t k = 0; k < n / 2; ++k)
    twiddle_[k] = std::polar(1.0, -2.0 * std::numbers::pi * double(k) / double(n));
  std::size_t bits = 0;
  while ((std::size_t{1} << bits) < n) ++bits;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t r = 0;
    for (std::size_t b = 0; b < bits; ++b)
      if (i & (std::size_t{1} << b)) r |= std::size_t{1} << (bits - 1 - b);
    bitrev_[i] = r;
  }
}

void RealFft::transform(std::complex<double>* a, bool inverse) const {
  for (std::size_t i = 0; i < n_; ++i)
    if (i < bitrev_[i]) std::swap(a[i], a[bitrev_[i]]);
  for (std::size_t len = 2; len <= n_; len <<= 1) {
    const std::size_t half = len / 2;
    const std::size_t step = n_ / len;
    for (std::size_t i = 0; i < n_; i += len) {
      for (std::size_t j = 0; j < half; ++j) {
        std::complex<double> w = twiddle_[j * step];
        if (inverse) w = std::conj(w);
        const std::complex<double> u = a[i + j];
        const std::complex<double> v = a[i + j + half] * w;
        a[i + j] = u + v;
        a[i + j + half] = u - v;
      }
    }
  }
}

void RealFft::forward(const double* in, std::complex<double>* spectrum) const {
  for (std::size_t i = 0; i < n_; ++i) work_[i] = {in[i], 0.0};
  transform(work_.data(), false);
  for (std::size_t k = 0; k <= n_ / 2; ++k) spectrum[k] = work_[k];
}

void RealFft::inverse(const std::complex<double>* spectrum, double* out) const {
  work_[0] = spectrum[0];
  for (std::size_t k = 1; k < n_ / 2; ++k) {
    work_[k] = spectrum[k];
    work_[n_ - k] = std::conj(spectrum[k]);
  }
  work_[n_ / 2] = spectrum[n_ / 2];
  transform(work_.data(), true);
  const double scale = 1.0 / double(n_);
  for (std::size_t i = 0; i < n_; ++i) out[i] = work_[i].real() * scale;
}

}  // namespace ldv::audio
