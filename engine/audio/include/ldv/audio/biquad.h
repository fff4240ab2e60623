#pragma once
// Second-order IIR sections and Butterworth designs (bilinear transform with pre-warping). Used for
// the speech band-pass; streaming, one sample at a time, no latency beyond the filters' own phase.
#include <complex>
#include <span>
#include <vector>

namespace ldv::audio {

struct BiquadCoefficients {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;  // a0 normalised to 1
  std::complex<double> response(double f_hz, double fs_hz) const;
};

class BiquadCascade {
 public:
  BiquadCascade() = default;
  explicit BiquadCascade(std::vector<BiquadCoefficients> sections);
  void append(const BiquadCascade& other);
  double process(double x);
  void process(std::span<double> samples);
  void reset();
  // Complex frequency response of the whole cascade.
  std::complex<double> response(double f_hz, double fs_hz) const;
  double magnitude_db(double f_hz, double fs_hz) const;
  bool empty() const { return sections_.empty(); }

 private:
  std::vector<BiquadCoefficients> sections_;
  std::vector<double> z1_, z2_;  // transposed direct form II state per section
};

// Butterworth filters of even order (2, 4, 6, ...); an odd order is rounded up.
BiquadCascade butterworth_lowpass(int order, double cutoff_hz, double fs_hz);
BiquadCascade butterworth_highpass(int order, double cutoff_hz, double fs_hz);
// High-pass at low_hz cascaded with low-pass at high_hz.
BiquadCascade butterworth_bandpass(int order, double low_hz, double high_hz, double fs_hz);

}  // namespace ldv::audio
