#pragma once
// Objective speech quality, computed here without third-party code (NOTES section 8). All take the
// clean reference and the degraded signal at the same rate and time alignment (see
// estimate_delay_samples); the longer one is truncated to the shorter.
#include <cstddef>
#include <span>

namespace ldv::audio {

// Short-Time Objective Intelligibility (Taal et al. 2011), as the reference implementation:
// resample to 10 kHz; drop 256-sample Hann frames (hop 128) more than 40 dB below the loudest clean
// frame and overlap-add the rest; STFT 256/128 with a 512-point FFT; 15 one-third-octave bands
// from 150 Hz; 30-frame segments (sliding by one frame); per band and segment scale the degraded
// envelope to the clean one's norm, clip at -15 dB SDR, correlate; average. STOI(x, x) = 1.
// Returns NaN when fewer than 30 non-silent frames remain.
double stoi(std::span<const double> clean, std::span<const double> degraded, double fs_hz);

struct SegSnrOptions {
  double frame_s = 0.030;
  double min_db = -10.0, max_db = 35.0;
  // The degraded signal is compared with the clean one scaled by the least-squares projection
  // a = <clean, degraded> / <clean, clean>, so a pure gain is not counted as noise and additive
  // uncorrelated noise gives its own SNR.
  bool gain_match = true;
  // Frames whose clean energy is this far below the loudest clean frame are skipped (pauses,
  // where any SNR is meaningless); <= 0 keeps every frame.
  double skip_silent_db = 40.0;
};
// Segmental SNR in dB: the mean over frames of the per-frame SNR clamped to [min_db, max_db].
double segmental_snr_db(std::span<const double> clean, std::span<const double> degraded,
                        double fs_hz, const SegSnrOptions& options = {});

// Log-spectral distance in dB (not nepers): the degraded signal is first scaled by the
// least-squares gain g = <clean, degraded> / <degraded, degraded>; then per 32 ms Hann frame
// (hop 16 ms, non-silent frames as for segSNR) the RMS over bins of 10 log10(P_clean / P_degraded),
// averaged over frames. Power floor: 1e-8 of the clean spectrum's peak (80 dB below it).
double log_spectral_distance_db(std::span<const double> clean, std::span<const double> degraded,
                                double fs_hz, double skip_silent_db = 40.0);

// Lag d (samples) maximising the cross-correlation of degraded[n] with clean[n - d], searched in
// [-max_lag, max_lag] (FFT-based); degraded is late by d samples.
long estimate_delay_samples(std::span<const double> clean, std::span<const double> degraded,
                            long max_lag);

}  // namespace ldv::audio
