// Speech clips and the scene's sound field (speech.h).
#include "ldv/sim/speech.h"

#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <random>

namespace ldv::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRepeatPauseS = 0.4;  // pause between repetitions inside a talk interval
constexpr double kMinDistanceM = 0.1;  // no source is closer than this (avoids 1/r blow-up)

// Clips shared between scenes/worlds that use the same file at the same rate.
std::shared_ptr<const SpeechClip> cached_clip(const std::filesystem::path& file, double rate_hz) {
  static std::mutex mutex;
  static std::vector<std::pair<std::pair<std::string, double>, std::shared_ptr<const SpeechClip>>>
      cache;
  const std::string key = std::filesystem::absolute(file).lexically_normal().string();
  std::lock_guard lock(mutex);
  for (const auto& [k, clip] : cache)
    if (k.first == key && k.second == rate_hz) return clip;
  auto clip = std::make_shared<SpeechClip>(load_speech(file, rate_hz));
  normalise_active_rms(*clip);
  cache.push_back({{key, rate_hz}, clip});
  return clip;
}

// Unit-RMS pink noise (Paul Kellet's filter on white noise), `n` samples.
std::vector<float> pink_noise(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> white(0.0, 1.0);
  std::vector<float> out(n);
  double b0 = 0, b1 = 0, b2 = 0, b3 = 0, b4 = 0, b5 = 0, b6 = 0;
  double sum2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = white(rng);
    b0 = 0.99886 * b0 + w * 0.0555179;
    b1 = 0.99332 * b1 + w * 0.0750759;
    b2 = 0.96900 * b2 + w * 0.1538520;
    b3 = 0.86650 * b3 + w * 0.3104856;
    b4 = 0.55000 * b4 + w * 0.5329522;
    b5 = -0.7616 * b5 - w * 0.0168980;
    const double v = b0 + b1 + b2 + b3 + b4 + b5 + b6 + w * 0.5362;
    b6 = w * 0.115926;
    out[i] = static_cast<float>(v);
    sum2 += v * v;
  }
  const double rms = std::sqrt(sum2 / std::max<std::size_t>(n, 1));
  if (rms > 0)
    for (float& v : out) v = static_cast<float>(v / rms);
  return out;
}

// Linear interpolation into a signal (0 outside).
double sample_at(const std::vector<float>& x, double index) {
  if (index < 0.0) return 0.0;
  const auto i = static_cast<std::size_t>(index);
  if (i + 1 >= x.size()) return i < x.size() ? x[i] : 0.0;
  const double f = index - static_cast<double>(i);
  return x[i] + f * (x[i + 1] - x[i]);
}

}  // namespace

SpeechClip load_speech(const std::filesystem::path& file, double target_rate_hz) {
  SF_INFO info{};
  SNDFILE* f = sf_open(file.string().c_str(), SFM_READ, &info);
  if (!f) throw SceneError(file.string() + ": cannot read sound file: " + sf_strerror(nullptr));
  std::vector<float> interleaved(static_cast<std::size_t>(info.frames) * info.channels);
  const sf_count_t got = sf_readf_float(f, interleaved.data(), info.frames);
  sf_close(f);
  if (got <= 0 || info.channels <= 0) throw SceneError(file.string() + ": no samples");
  std::vector<float> mono(static_cast<std::size_t>(got));
  for (sf_count_t i = 0; i < got; ++i)
    mono[i] = interleaved[static_cast<std::size_t>(i) * info.channels];
  SpeechClip clip;
  clip.sample_rate_hz = target_rate_hz;
  clip.samples = resample(mono, info.samplerate, target_rate_hz);
  return clip;
}

std::vector<float> resample(const std::vector<float>& in, double from_rate_hz, double to_rate_hz) {
  if (in.empty() || from_rate_hz == to_rate_hz) return in;
  const double ratio = to_rate_hz / from_rate_hz;
  const auto n_out = static_cast<std::size_t>(std::floor(in.size() * ratio));
  std::vector<float> out(n_out);
  // Cut-off at the lower Nyquist frequency (relative to the input rate), Hann-windowed sinc.
  const double cutoff = std::min(1.0, ratio) * 0.95;  // fraction of the input Nyquist
  constexpr int kHalf = 16;                           // taps each side at the lower rate
  const double half_width = kHalf / std::min(1.0, ratio);
  for (std::size_t j = 0; j < n_out; ++j) {
    const double centre = j / ratio;
    const auto lo = static_cast<long>(std::ceil(centre - half_width));
    const auto hi = static_cast<long>(std::floor(centre + half_width));
    double acc = 0.0;
    for (long i = std::max(lo, 0L); i <= std::min(hi, static_cast<long>(in.size()) - 1); ++i) {
      const double x = i - centre;
      const double arg = kPi * cutoff * x;
      const double sinc = std::abs(arg) < 1e-12 ? 1.0 : std::sin(arg) / arg;
      const double window = 0.5 + 0.5 * std::cos(kPi * x / (half_width + 1.0));
      acc += in[static_cast<std::size_t>(i)] * cutoff * sinc * window;
    }
    out[j] = static_cast<float>(acc);
  }
  return out;
}

void normalise_active_rms(SpeechClip& clip) {
  const auto frame = std::max<std::size_t>(1, static_cast<std::size_t>(0.02 * clip.sample_rate_hz));
  std::vector<double> energy;
  for (std::size_t i = 0; i + frame <= clip.samples.size(); i += frame) {
    double e = 0;
    for (std::size_t k = 0; k < frame; ++k) e += double(clip.samples[i + k]) * clip.samples[i + k];
    energy.push_back(e / frame);
  }
  if (energy.empty()) return;
  const double loudest = *std::max_element(energy.begin(), energy.end());
  if (!(loudest > 0)) return;
  double sum = 0;
  std::size_t count = 0;
  for (double e : energy)
    if (e >= loudest * 1e-3) {  // within 30 dB of the loudest frame
      sum += e;
      ++count;
    }
  const double rms = std::sqrt(sum / count);
  for (float& v : clip.samples) v = static_cast<float>(v / rms);
}

SoundField::SoundField(const Scene& scene, std::uint64_t seed, double sample_rate_hz)
    : rate_hz_(sample_rate_hz) {
  for (const PersonSpec& p : scene.people) {
    Talker t;
    t.id = p.id;
    t.gain_pa = spl_to_pa(p.speech_level_db_spl_1m);
    t.talking = p.talking;
    if (!p.speech_file.empty()) t.clip = cached_clip(scene.speech_path(p), sample_rate_hz);
    talkers_.push_back(std::move(t));
  }
  std::uint64_t k = 0;
  for (const NoiseSourceSpec& n : scene.noise) {
    Noise s;
    s.position_world = n.position_world;
    s.gain_pa = spl_to_pa(n.level_db_spl_1m);
    s.hum = n.kind == "hum";
    s.frequency_hz = n.frequency_hz;
    if (!s.hum)
      s.loop = pink_noise(static_cast<std::size_t>(8.0 * sample_rate_hz), seed * 1000003ULL + ++k);
    noise_.push_back(std::move(s));
  }
}

bool SoundField::has_speech(int person_id) const {
  for (const Talker& t : talkers_)
    if (t.id == person_id) return t.clip && !t.clip->samples.empty();
  return false;
}

double SoundField::person_emission_pa(int person_id, double t_s) const {
  for (const Talker& t : talkers_) {
    if (t.id != person_id || !t.clip || t.clip->samples.empty()) continue;
    for (const TalkInterval& iv : t.talking) {
      if (t_s < iv.start_s || t_s >= iv.end_s) continue;
      const double period = t.clip->duration_s() + kRepeatPauseS;
      const double local = std::fmod(t_s - iv.start_s, period);
      return t.gain_pa * sample_at(t.clip->samples, local * t.clip->sample_rate_hz);
    }
  }
  return 0.0;
}

double SoundField::noise_emission_pa(std::size_t index, double t_s) const {
  if (index >= noise_.size()) return 0.0;
  const Noise& n = noise_[index];
  if (n.hum) {
    // Mains hum: fundamental and two harmonics, unit RMS overall.
    const double w = 2.0 * kPi * n.frequency_hz * t_s;
    const double v = std::sin(w) + 0.5 * std::sin(2 * w + 0.3) + 0.3 * std::sin(3 * w + 1.1);
    return n.gain_pa * v / std::sqrt(0.5 * (1.0 + 0.25 + 0.09));
  }
  const double len = static_cast<double>(n.loop.size());
  double idx = std::fmod(t_s * rate_hz_, len);
  if (idx < 0) idx += len;
  return n.gain_pa * sample_at(n.loop, idx);
}

double SoundField::pressure_pa(const Eigen::Vector3d& point_world, double t_s,
                               const std::map<int, Eigen::Vector3d>& mouths_world) const {
  double p = 0.0;
  for (const Talker& t : talkers_) {
    const auto it = mouths_world.find(t.id);
    if (it == mouths_world.end() || !t.clip) continue;
    const double r = std::max((point_world - it->second).norm(), kMinDistanceM);
    p += person_emission_pa(t.id, t_s - r / kSpeedOfSound_m_s) / r;
  }
  for (std::size_t i = 0; i < noise_.size(); ++i) {
    const double r = std::max((point_world - noise_[i].position_world).norm(), kMinDistanceM);
    p += noise_emission_pa(i, t_s - r / kSpeedOfSound_m_s) / r;
  }
  return p;
}

}  // namespace ldv::sim
