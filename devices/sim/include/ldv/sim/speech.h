#pragma once
// Speech recordings (assets/speech/, made by scripts/make-speech with espeak-ng at 16 kHz) and
// the sound field they make in a scene: each talking person's speech at its level in dB SPL at
// 1 m, spreading as 1/r with a delay of r / 343 m/s, plus the scene's noise sources (pink noise,
// mains hum). Pressures in pascals.
#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <vector>

#include "ldv/sim/scene.h"

namespace ldv::sim {

constexpr double kSpeedOfSound_m_s = 343.0;
constexpr double kReferencePressurePa = 20e-6;  // 0 dB SPL

// RMS sound pressure of a level in dB SPL (60 dB -> 20 mPa).
inline double spl_to_pa(double level_db_spl) {
  return kReferencePressurePa * std::pow(10.0, level_db_spl / 20.0);
}

struct SpeechClip {
  std::vector<float> samples;  // mono
  double sample_rate_hz = 48000;
  double duration_s() const { return samples.size() / sample_rate_hz; }
};

// Reads a mono (or first channel of a multi-channel) sound file with libsndfile and resamples it
// to target_rate_hz. Throws SceneError("<file>: message") when it cannot be read.
SpeechClip load_speech(const std::filesystem::path& file, double target_rate_hz = 48000);

// Band-limited resampling (windowed-sinc interpolation with an anti-alias cut-off at the lower
// of the two Nyquist frequencies).
std::vector<float> resample(const std::vector<float>& in, double from_rate_hz, double to_rate_hz);

// Scales a clip so that its RMS over active frames (20 ms frames within 30 dB of the loudest)
// is 1: the speech level in dB SPL then sets the pressure directly.
void normalise_active_rms(SpeechClip& clip);

// The scene's sound sources, sampled at one rate. Deterministic in the seed.
class SoundField {
 public:
  SoundField(const Scene& scene, std::uint64_t seed, double sample_rate_hz = 48000);

  double sample_rate_hz() const { return rate_hz_; }

  // What person `person_id` says, as pressure at 1 m (Pa) at emission time t_s: the clip played
  // from the start of each talk interval (repeated with a 0.4 s pause while the interval lasts).
  double person_emission_pa(int person_id, double t_s) const;
  bool has_speech(int person_id) const;
  // Noise source i at 1 m at emission time t_s.
  double noise_emission_pa(std::size_t index, double t_s) const;

  // Pressure at a point at time t_s, given the mouths' positions (person id -> mouth, W): each
  // source contributes emission(t - r / c) / r with r >= 0.1 m.
  double pressure_pa(const Eigen::Vector3d& point_world, double t_s,
                     const std::map<int, Eigen::Vector3d>& mouths_world) const;

 private:
  struct Talker {
    int id = 0;
    double gain_pa = 0;  // RMS pressure at 1 m
    std::vector<TalkInterval> talking;
    std::shared_ptr<const SpeechClip> clip;
  };
  struct Noise {
    Eigen::Vector3d position_world = Eigen::Vector3d::Zero();
    double gain_pa = 0;
    bool hum = false;
    double frequency_hz = 50;
    std::vector<float> loop;  // unit-RMS pink noise, looped
  };
  double rate_hz_;
  std::vector<Talker> talkers_;
  std::vector<Noise> noise_;
};

}  // namespace ldv::sim
