#pragma once
// A small radix-2 FFT for real signals (no third-party FFT library is a dependency). Sizes are
// powers of two; twiddles and bit reversal are precomputed once per size.
#include <complex>
#include <cstddef>
#include <vector>

namespace ldv::audio {

class RealFft {
 public:
  // n: a power of two >= 2.
  explicit RealFft(std::size_t n);
  std::size_t size() const { return n_; }
  std::size_t bins() const { return n_ / 2 + 1; }
  // spectrum[k] = sum_t in[t] exp(-2 pi i k t / n), k = 0..n/2. `in` has n samples.
  void forward(const double* in, std::complex<double>* spectrum) const;
  // The inverse of forward (including the 1/n): `spectrum` has n/2+1 bins, `out` gets n samples.
  void inverse(const std::complex<double>* spectrum, double* out) const;

 private:
  void transform(std::complex<double>* data, bool inverse) const;
  std::size_t n_;
  std::vector<std::complex<double>> twiddle_;
  std::vector<std::size_t> bitrev_;
  mutable std::vector<std::complex<double>> work_;
};

bool is_power_of_two(std::size_t n);

}  // namespace ldv::audio
