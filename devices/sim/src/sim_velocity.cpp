// The simulated LDV velocity output, as the host's sound card receives it.
//
// Signal chain per sample (NOTES 5; the model and its numbers: docs/scene-format.md, "Velocity
// output"):
//   pressure at the spot  p(t) = sum over talkers  p_1m(t - r/c) / r  + noise sources the same way
//                         (p_1m: the speech clip at unit active RMS times 20 uPa 10^(L/20), i.e.
//                         20 mPa at 60 dB SPL; r from the mouth to the spot, c = 343 m/s)
//   surface velocity      v_n = sum of resonant modes (2nd-order band-pass, peak gain `gain` in
//                         (m/s)/Pa at f0, quality q) + mobility_m_s_per_pa * p   (scene's numbers).
//                         A mode below the speech band is a panel's fundamental: above it the
//                         band-pass falls as gain f0 / (q f), the mass law 2 / (2 pi f m_s) of a
//                         panel of surface mass m_s under the doubled (blocked) pressure 2p,
//                         when gain = 2 q / (2 pi f0 m_s); the scenes' numbers are derived so.
//   along the beam        v = v_n * |cos incidence| (the LDV sees the projection on its axis)
//   LDV noise floor       in-band RMS over 300-3000 Hz velocity_noise_density(level, range):
//                         0.02 um/s at full level on retro tape, ~0.7-1.3 um/s at the levels
//                         untreated surfaces give at 30 m (11-21); level = the true level at the
//                         spot. Spectrum of an FM discriminator above threshold: density rising
//                         as f (first difference of white noise), see sim_ldv.h
//   speckle events        spikes (a speckle phase jump of up to 2 pi moves the measured
//                         displacement by lambda / (4 pi) * dphi, within 0.05-0.3 ms) and dropouts
//                         (0.5-5 ms of the no-signal hiss: white, the in-band figure at level 0),
//                         at a rate that rises at low level and while the spot moves (a new
//                         speckle every spot diameter)
//   volts                 v / range + ADC noise, clipped at +-10 V.
// The beam, people and level are sampled once per millisecond tick aligned to the absolute sample
// index, and all randomness is hashed from (seed, sample or tick index), so the output does not
// depend on the block sizes the reader asks for. Samples exist once the clock has passed them; a
// reader that falls more than kBufferS behind loses the oldest (reported as dropped_samples).
#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>

#include "ldv/sim/speech.h"
#include "ldv_model_internal.h"
#include "sim_ldv_internal.h"

namespace ldv::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kBufferS = 8.0;     // capture ring buffer of the host's sound card driver
constexpr double kClipVolts = 10.0;  // the controller's analog output swing
constexpr double kTickS = 0.001;     // beam / people / level sampling period
constexpr double kDropoutFraction = 0.5;

// RBJ band-pass (constant 0 dB peak) scaled to `gain` at f0: the velocity response of one mode.
struct Biquad {
  double b0 = 0, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
  double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
  double process(double x) {
    const double y = b0 * x + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
    x2 = x1;
    x1 = x;
    y2 = y1;
    y1 = y;
    return y;
  }
};

Biquad mode_filter(const SurfaceMode& m, double rate_hz) {
  Biquad f;
  const double f0 = std::clamp(m.frequency_hz, 1.0, 0.45 * rate_hz);
  const double w = 2.0 * kPi * f0 / rate_hz;
  const double alpha = std::sin(w) / (2.0 * std::max(m.q, 0.1));
  const double a0 = 1.0 + alpha;
  f.b0 = m.gain * alpha / a0;
  f.b1 = 0.0;
  f.b2 = -m.gain * alpha / a0;
  f.a1 = -2.0 * std::cos(w) / a0;
  f.a2 = (1.0 - alpha) / a0;
  return f;
}

std::map<int, Eigen::Vector3d> mouths_at(const World& world, double t) {
  std::map<int, Eigen::Vector3d> m;
  for (const PersonState& p : world.people_at(t)) m[p.id] = p.mouth_world;
  return m;
}

class SimVelocitySource final : public VelocitySource {
 public:
  SimVelocitySource(std::shared_ptr<World> world, std::shared_ptr<Clock> clock,
                    std::shared_ptr<Vibrometer> ldv, std::uint64_t seed, double rate_hz)
      : world_(std::move(world)),
        clock_(std::move(clock)),
        ldv_(std::dynamic_pointer_cast<SimVibrometer>(ldv)),
        seed_(seed),
        rate_hz_(rate_hz),
        params_(ldv_ ? ldv_->params() : LevelModelParams::from_scene(world_->scene())),
        field_(world_->scene(), seed, rate_hz),
        tick_len_(std::max<std::uint64_t>(
            1, static_cast<std::uint64_t>(std::lround(kTickS * rate_hz)))) {}

  double sample_rate_hz() const override { return rate_hz_; }

  Result<VelocityBlock> read(std::size_t frames, double timeout_s) override {
    std::lock_guard lock(mutex_);
    if (frames == 0) return Status(StatusCode::invalid_argument, "velocity read of 0 frames");
    if (!started_) {
      next_index_ = static_cast<std::uint64_t>(std::ceil(clock_->now_s() * rate_hz_));
      started_ = true;
    }
    VelocityBlock block;
    block.sample_rate_hz = rate_hz_;
    // Overflow: the driver kept only the newest kBufferS seconds.
    const auto available = static_cast<std::uint64_t>(std::floor(clock_->now_s() * rate_hz_));
    const auto buffer = static_cast<std::uint64_t>(kBufferS * rate_hz_);
    if (available > next_index_ + buffer) {
      block.dropped_samples = available - buffer - next_index_;
      next_index_ += block.dropped_samples;
      reset_surface();  // the signal is discontinuous anyway
    }
    const double end_s = static_cast<double>(next_index_ + frames) / rate_hz_;
    if (end_s - clock_->now_s() > timeout_s + 1e-9)
      return Status(StatusCode::timeout, "velocity block of " + std::to_string(frames) +
                                             " frames needs " +
                                             std::to_string(end_s - clock_->now_s()) +
                                             " s, timeout " + std::to_string(timeout_s) + " s");
    clock_->sleep_until(end_s);
    block.start_time_s = static_cast<double>(next_index_) / rate_hz_;
    block.volts.resize(frames);
    for (std::size_t i = 0; i < frames; ++i)
      block.volts[i] = static_cast<float>(sample(next_index_ + i));
    next_index_ += frames;
    return block;
  }

 private:
  struct Tick {
    bool hit = false;
    int key = kNoSurface;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    double cos_incidence = 1;
    double level = 0;
    double sigma_v = 0;          // noise per sample, m/s
    double sigma_no_signal = 0;  // hiss during dropouts, m/s
    double range_m_s_per_v = 1e-3;
    std::map<int, Eigen::Vector3d> mouths;
  };

  void reset_surface() {
    modes_.clear();
    mobility_ = 0;
    have_tick_ = false;
    event_end_ = 0;
  }

  void set_surface(const BeamHit& hit) {
    modes_.clear();
    mobility_ = 0;
    if (hit.surface) {
      for (const SurfaceMode& m : hit.surface->modes) modes_.push_back(mode_filter(m, rate_hz_));
      mobility_ = hit.surface->mobility_m_s_per_pa;
    } else if (hit.person_id >= 0) {
      const PersonSpec* p = world_->scene().person(hit.person_id);
      mobility_ = p ? p->mobility_m_s_per_pa : 0.0;
    } else {
      mobility_ = 1e-6;  // the calibration board: stiff card on a frame
    }
  }

  void enter_tick(std::uint64_t tick_index) {
    const double t = static_cast<double>(tick_index * tick_len_) / rate_hz_;
    const BeamHit hit = world_->trace_beam_at(t);
    Tick next;
    next.hit = hit.hit;
    next.key = hit.hit ? surface_key(hit) : kNoSurface;
    next.point = hit.point_world;
    next.cos_incidence = hit.incidence_cos;
    const bool laser = ldv_ ? ldv_->laser_state() : world_->beam_state_at(t).laser_on;
    const double step = ldv_ ? ldv_->focus_position_at(t) : world_->beam_state_at(t).focus_step;
    next.level = laser ? true_level_for_hit(hit, step, seed_, params_) : 0.0;
    const double range_mm = ldv_ ? ldv_->range_mm_s_per_v() : 1.0;
    next.range_m_s_per_v = range_mm * 1e-3;
    // Floor: first difference of white noise of this sigma (in-band RMS as documented above).
    next.sigma_v = velocity_noise_white_sigma(
        velocity_noise_inband_rms(next.level, range_mm, params_), rate_hz_);
    // Dropout hiss: white, with the level-0 in-band figure in 300-3000 Hz.
    const double white_per_sample =
        std::sqrt(0.5 * rate_hz_ / (kVelocityNoiseBandHighHz - kVelocityNoiseBandLowHz));
    next.sigma_no_signal = velocity_noise_inband_rms(0.0, range_mm, params_) * white_per_sample;
    next.mouths = mouths_at(*world_, t);

    // Spot speed over the last tick; a jump to another surface is a dropout of its own.
    double speed = 0.0;
    bool jumped = false;
    if (have_tick_) {
      if (next.key != tick_.key) {
        jumped = true;
      } else if (next.hit) {
        speed = (next.point - tick_.point).norm() / kTickS;
      }
    }
    if (!have_tick_ || jumped) set_surface(hit);
    const double diameter = spot_diameter_m(hit.distance_m, 0.0, params_);
    const double rate = speckle_event_rate_hz(next.level, speed, diameter, params_);
    const std::uint64_t h = hash_combine(seed_ ^ 0x5b1cedULL, tick_index);
    const std::uint64_t first = tick_index * tick_len_;
    if (jumped || hash_uniform(h) < 1.0 - std::exp(-rate * kTickS)) {
      const bool dropout = jumped || hash_uniform(hash_combine(h, 1)) < kDropoutFraction;
      const std::uint64_t start =
          first + static_cast<std::uint64_t>(hash_uniform(hash_combine(h, 2)) * tick_len_);
      if (dropout) {
        const double dur = 0.5e-3 + 4.5e-3 * hash_uniform(hash_combine(h, 3));
        event_dropout_ = true;
        event_start_ = start;
        event_end_ = std::max(event_end_, start + static_cast<std::uint64_t>(dur * rate_hz_) + 1);
      } else {
        // Speckle phase jump dphi: the decoded displacement jumps lambda / (4 pi) dphi.
        const double dphi = (hash_uniform(hash_combine(h, 4)) < 0.5 ? -1.0 : 1.0) *
                            (0.5 + (2.0 * kPi - 0.5) * hash_uniform(hash_combine(h, 5)));
        const double width_s = 0.05e-3 + 0.25e-3 * hash_uniform(hash_combine(h, 6));
        spike_start_ = start;
        spike_len_ = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(width_s * rate_hz_));
        spike_area_m_ = params_.wavelength_m / (4.0 * kPi) * dphi;
      }
    }
    tick_ = std::move(next);
    have_tick_ = true;
    current_tick_ = tick_index;
  }

  double sample(std::uint64_t index) {
    const std::uint64_t tick_index = index / tick_len_;
    if (!have_tick_ || tick_index != current_tick_) enter_tick(tick_index);
    const double t = static_cast<double>(index) / rate_hz_;
    double v = 0.0;
    if (tick_.hit) {
      const double p = field_.pressure_pa(tick_.point, t, tick_.mouths);
      double vn = mobility_ * p;
      for (Biquad& m : modes_) vn += m.process(p);
      v = vn * tick_.cos_incidence;
    }
    const double n = hash_normal(hash_combine(seed_ ^ 0x7015eULL, index));
    if (index >= event_start_ && index < event_end_ && event_dropout_) {
      v = tick_.sigma_no_signal * n;  // no carrier: the demodulator outputs hiss
    } else {
      // Flat displacement noise -> velocity density ~ f: w[n] - w[n-1], w hashed per index.
      const double n_prev =
          index > 0 ? hash_normal(hash_combine(seed_ ^ 0x7015eULL, index - 1)) : 0.0;
      v += tick_.sigma_v * (n - n_prev);
    }
    if (spike_len_ > 0 && index >= spike_start_ && index < spike_start_ + spike_len_) {
      // Raised-cosine velocity pulse whose integral is the displacement jump.
      const double u = (static_cast<double>(index - spike_start_) + 0.5) / spike_len_;
      const double dt = static_cast<double>(spike_len_) / rate_hz_;
      v += spike_area_m_ / dt * (1.0 - std::cos(2.0 * kPi * u));
    }
    const double adc = params_.adc_noise_v_rthz * std::sqrt(0.5 * rate_hz_) *
                       hash_normal(hash_combine(seed_ ^ 0xadcULL, index));
    const double volts = v / tick_.range_m_s_per_v + adc;
    return std::clamp(volts, -kClipVolts, kClipVolts);
  }

  std::shared_ptr<World> world_;
  std::shared_ptr<Clock> clock_;
  std::shared_ptr<SimVibrometer> ldv_;
  std::uint64_t seed_;
  double rate_hz_;
  LevelModelParams params_;
  SoundField field_;
  std::uint64_t tick_len_;

  std::mutex mutex_;
  bool started_ = false;
  std::uint64_t next_index_ = 0;
  bool have_tick_ = false;
  std::uint64_t current_tick_ = 0;
  Tick tick_;
  std::vector<Biquad> modes_;
  double mobility_ = 0;
  bool event_dropout_ = false;
  std::uint64_t event_start_ = 0, event_end_ = 0;
  std::uint64_t spike_start_ = 0, spike_len_ = 0;
  double spike_area_m_ = 0;
};

}  // namespace

namespace {

// Integral of 4 sin^2(pi f / fs) over [f1, f2]: the in-band power gain of a first difference
// per unit one-sided density of its input, times fs / 2.
double difference_band_gain(double f1, double f2, double fs) {
  return 2.0 * ((f2 - f1) -
                fs / (2.0 * kPi) * (std::sin(2.0 * kPi * f2 / fs) - std::sin(2.0 * kPi * f1 / fs)));
}

}  // namespace

double velocity_noise_inband_rms(double level, double range_mm_s_per_v,
                                 const LevelModelParams& params) {
  return velocity_noise_density(level, range_mm_s_per_v, params);
}

double velocity_noise_white_sigma(double inband_rms_m_s, double sample_rate_hz) {
  const double f2 = std::min(kVelocityNoiseBandHighHz, 0.5 * sample_rate_hz);
  const double g = difference_band_gain(kVelocityNoiseBandLowHz, f2, sample_rate_hz);
  // P_band = (2 s^2 / fs) * g  ->  s = rms / sqrt(2 g / fs)
  return g > 0.0 ? inband_rms_m_s / std::sqrt(2.0 * g / sample_rate_hz) : 0.0;
}

double velocity_noise_density_at(double f_hz, double level, double range_mm_s_per_v,
                                 const LevelModelParams& params, double sample_rate_hz) {
  const double s = velocity_noise_white_sigma(
      velocity_noise_inband_rms(level, range_mm_s_per_v, params), sample_rate_hz);
  return s * std::sqrt(2.0 / sample_rate_hz) * 2.0 *
         std::abs(std::sin(kPi * f_hz / sample_rate_hz));
}

std::shared_ptr<VelocitySource> make_sim_velocity_source(std::shared_ptr<World> world,
                                                         std::shared_ptr<Clock> clock,
                                                         std::shared_ptr<Vibrometer> ldv,
                                                         std::uint64_t seed,
                                                         double sample_rate_hz) {
  return std::make_shared<SimVelocitySource>(std::move(world), std::move(clock), std::move(ldv),
                                             seed, sample_rate_hz);
}

std::vector<float> clean_speech_pa_at_1m(const World& world, int person_id, double start_s,
                                         std::size_t frames, double sample_rate_hz) {
  if (!world.scene().person(person_id)) return {};
  const SoundField field(world.scene(), world.seed(), sample_rate_hz);
  if (!field.has_speech(person_id)) return {};
  std::vector<float> out(frames);
  for (std::size_t i = 0; i < frames; ++i)
    out[i] = static_cast<float>(field.person_emission_pa(person_id, start_s + i / sample_rate_hz));
  return out;
}

std::vector<float> clean_speech_pa_at(const World& world, int person_id,
                                      const Eigen::Vector3d& point_world, double start_s,
                                      std::size_t frames, double sample_rate_hz) {
  if (!world.scene().person(person_id)) return {};
  const SoundField field(world.scene(), world.seed(), sample_rate_hz);
  if (!field.has_speech(person_id)) return {};
  std::vector<float> out(frames);
  const auto tick =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(kTickS * sample_rate_hz)));
  Eigen::Vector3d mouth = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < frames; ++i) {
    const double t = start_s + i / sample_rate_hz;
    if (i % tick == 0) {
      for (const PersonState& p : world.people_at(t))
        if (p.id == person_id) mouth = p.mouth_world;
    }
    const double r = std::max((point_world - mouth).norm(), 0.1);
    out[i] = static_cast<float>(field.person_emission_pa(person_id, t - r / kSpeedOfSound_m_s) / r);
  }
  return out;
}

}  // namespace ldv::sim
