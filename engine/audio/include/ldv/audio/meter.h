#pragma once
// Live measurements of the audio for the UI: level (RMS and peak, dBFS), an SNR estimate, the
// latest spectrum column and a scrolling spectrogram. Plain data out (LiveMeasurements is copied
// into the engine's snapshot); the meter itself is fed on the audio path.
#include <cstddef>
#include <span>
#include <vector>

#include "ldv/audio/fft.h"

namespace ldv::audio {

struct LiveMeasurements {
  double time_s = 0.0;           // audio time of the newest sample
  double level_dbfs = -120.0;    // RMS over ~100 ms
  double peak_dbfs = -120.0;     // peak with a 1.5 s hold/decay
  double snr_estimate_db = 0.0;  // from the enhancer when given, else the meter's own estimate
  double bin_hz = 0.0;
  std::vector<float> spectrum_db;  // newest column, dBFS per bin, 0..fs/2
};

struct Spectrogram {
  std::size_t columns = 0, bins = 0;
  double column_period_s = 0.0, bin_hz = 0.0;
  std::vector<float> db;  // columns x bins, oldest column first
};

class LiveMeter {
 public:
  LiveMeter(double fs_hz, std::size_t fft_size = 512, std::size_t spectrogram_columns = 256);
  // Feeds audio; `snr_db` is the pipeline's estimate (NaN: the meter estimates it itself).
  void push(std::span<const float> audio, double snr_db);
  const LiveMeasurements& latest() const { return latest_; }
  Spectrogram spectrogram() const;

 private:
  void column();
  double fs_;
  RealFft fft_;
  std::size_t hop_;
  std::vector<double> window_, frame_, buf_;
  std::vector<std::complex<double>> spec_;
  std::size_t fill_ = 0;
  std::vector<float> ring_;  // spectrogram ring, columns_ x bins
  std::size_t columns_, next_col_ = 0, cols_filled_ = 0;
  double rms_power_ = 0.0, peak_ = 0.0, peak_decay_ = 0.0, power_coef_ = 0.0;
  double noise_floor_ = 0.0, speech_power_ = 0.0;
  std::size_t samples_ = 0;
  LiveMeasurements latest_;
};

}  // namespace ldv::audio
