#include "ldv/audio/meter.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ldv::audio {

LiveMeter::LiveMeter(double fs_hz, std::size_t fft_size, std::size_t spectrogram_columns)
    : fs_(fs_hz),
      fft_(fft_size),
      hop_(fft_size / 2),
      window_(fft_size),
      frame_(fft_size),
      buf_(fft_size, 0.0),
      spec_(fft_size / 2 + 1),
      ring_(spectrogram_columns * (fft_size / 2 + 1), -120.0f),
      columns_(spectrogram_columns) {
  for (std::size_t i = 0; i < fft_size; ++i)
    window_[i] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * double(i) / double(fft_size));
  power_coef_ = std::exp(-1.0 / (0.1 * fs_hz));
  peak_decay_ = std::exp(-1.0 / (1.5 * fs_hz));
  latest_.bin_hz = fs_hz / double(fft_size);
  latest_.spectrum_db.assign(fft_size / 2 + 1, -120.0f);
}

void LiveMeter::column() {
  const std::size_t n = fft_.size();
  double wsum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    frame_[i] = buf_[i] * window_[i];
    wsum += window_[i];
  }
  fft_.forward(frame_.data(), spec_.data());
  const std::size_t bins = spec_.size();
  float* col = ring_.data() + next_col_ * bins;
  double frame_power = 0.0;
  for (std::size_t k = 0; k < bins; ++k) {
    // dBFS: a full-scale sine reads 0 dB in its bin.
    const double mag = 2.0 * std::abs(spec_[k]) / wsum;
    col[k] = float(20.0 * std::log10(mag + 1e-9));
    frame_power += std::norm(spec_[k]);
  }
  latest_.spectrum_db.assign(col, col + bins);
  next_col_ = (next_col_ + 1) % columns_;
  cols_filled_ = std::min(cols_filled_ + 1, columns_);
  // The meter's own SNR: frame power against a floor that drops at once and rises ~2 dB/s.
  const double per_s = fs_ / double(hop_);
  if (noise_floor_ <= 0.0) noise_floor_ = frame_power;
  noise_floor_ =
      std::min(std::max(frame_power, 1e-300), noise_floor_ * std::pow(10.0, 0.2 / per_s));
  speech_power_ = 0.9 * speech_power_ + 0.1 * frame_power;
  std::copy(buf_.begin() + std::ptrdiff_t(hop_), buf_.end(), buf_.begin());
  fill_ = n - hop_;
}

void LiveMeter::push(std::span<const float> audio, double snr_db) {
  for (float s : audio) {
    const double v = s;
    rms_power_ = power_coef_ * rms_power_ + (1.0 - power_coef_) * v * v;
    peak_ = std::max(std::abs(v), peak_ * peak_decay_);
    buf_[fill_] = v;
    if (++fill_ == buf_.size()) column();
  }
  samples_ += audio.size();
  latest_.time_s = double(samples_) / fs_;
  latest_.level_dbfs = std::max(-120.0, 10.0 * std::log10(rms_power_ + 1e-300));
  latest_.peak_dbfs = std::max(-120.0, 20.0 * std::log10(peak_ + 1e-300));
  if (std::isfinite(snr_db)) {
    latest_.snr_estimate_db = snr_db;
  } else {
    const double excess = std::max(speech_power_ - noise_floor_, 0.0);
    latest_.snr_estimate_db =
        std::clamp(10.0 * std::log10((excess + 1e-300) / (noise_floor_ + 1e-300)), -30.0, 60.0);
  }
}

Spectrogram LiveMeter::spectrogram() const {
  Spectrogram s;
  s.bins = spec_.size();
  s.columns = cols_filled_;
  s.column_period_s = double(hop_) / fs_;
  s.bin_hz = latest_.bin_hz;
  s.db.reserve(s.columns * s.bins);
  const std::size_t first = cols_filled_ < columns_ ? 0 : next_col_;
  for (std::size_t c = 0; c < cols_filled_; ++c) {
    const float* col = ring_.data() + ((first + c) % columns_) * s.bins;
    s.db.insert(s.db.end(), col, col + s.bins);
  }
  return s;
}

}  // namespace ldv::audio
