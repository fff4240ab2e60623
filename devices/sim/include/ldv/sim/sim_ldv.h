#pragma once
// The simulated LDV (Polytec OFV-5000 controller + OFV-505 head) and its velocity output, on a
// shared World and Clock. Every command costs a serial round trip of device time; focus moves
// cost motor travel and settling; the built-in autofocus sweeps its span (about 15 s for the full
// range) and can be fooled by secondary peaks. The velocity output is the surface velocity at the
// spot driven by the people's speech and the noise sources, through the surface's modes, plus a
// level-dependent noise floor, speckle spikes and dropouts; volts = velocity / range, +-10 V.
//
// The truth accessors at the end are for tests and benchmarks only: the engine never calls them.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "ldv/devices/clock.h"
#include "ldv/devices/velocity_source.h"
#include "ldv/devices/vibrometer.h"
#include "ldv/sim/ldv_model.h"
#include "ldv/sim/world.h"

namespace ldv::sim {

// Model parameters come from the scene (LevelModelParams::from_scene(world->scene())).
std::shared_ptr<Vibrometer> make_sim_vibrometer(std::shared_ptr<World> world,
                                                std::shared_ptr<Clock> clock, std::uint64_t seed);
// Same with explicit parameters (tests).
std::shared_ptr<Vibrometer> make_sim_vibrometer(std::shared_ptr<World> world,
                                                std::shared_ptr<Clock> clock, std::uint64_t seed,
                                                const LevelModelParams& params);

// `ldv` supplies the velocity range (and must be a simulated vibrometer for that; otherwise the
// range stays 1 mm/s/V). The first read starts at the clock's time of that call.
std::shared_ptr<VelocitySource> make_sim_velocity_source(std::shared_ptr<World> world,
                                                         std::shared_ptr<Clock> clock,
                                                         std::shared_ptr<Vibrometer> ldv,
                                                         std::uint64_t seed,
                                                         double sample_rate_hz = 48000);

// ---- velocity noise floor (docs/scene-format.md, "Velocity output") -------------------------
//
// The paper's figures (0.02 um/s on retro tape, "on the order of 1.0 um/s" untreated, 1 mm/s/V
// range) are read as in-band RMS totals over its voice band, 300-3000 Hz ("basic frequency
// range from 300 to 3000 Hz"), not as densities: velocity_noise_density() of ldv_model.h gives
// that in-band figure in m/s at a level. Its spectrum is the FM discriminator's (the velocity
// decoder demodulates the Doppler carrier): white phase noise on the carrier, i.e. a flat
// displacement noise, so the velocity density rises in proportion to f (a first difference of
// white noise at the sample rate: 2 sin(pi f / fs), which also rolls it off near Nyquist).
constexpr double kVelocityNoiseBandLowHz = 300.0;
constexpr double kVelocityNoiseBandHighHz = 3000.0;

// RMS of the LDV's velocity noise floor over 300-3000 Hz (m/s) at this level and range; the
// sound card's ADC noise is not included.
double velocity_noise_inband_rms(double level, double range_mm_s_per_v,
                                 const LevelModelParams& params);
// One-sided amplitude spectral density of that floor at f_hz (m/s per sqrt(Hz)) for a stream
// sampled at sample_rate_hz.
double velocity_noise_density_at(double f_hz, double level, double range_mm_s_per_v,
                                 const LevelModelParams& params, double sample_rate_hz = 48000);
// Per-sample standard deviation of the white sequence w whose first difference w[n] - w[n-1] is
// the floor (so the floor's per-sample RMS is sqrt(2) times this).
double velocity_noise_white_sigma(double inband_rms_m_s, double sample_rate_hz = 48000);

// ---- truth (tests and benchmarks only) ------------------------------------------------------

struct LdvTruth {
  BeamHit hit;  // where the beam is now
  bool laser_on = true;
  int focus_step = 0;             // where the focus motor is now
  double distance_m = 0;          // focus distance D of the hit (0 when nothing is hit)
  double best_focus_step = 0;     // true best step for D (NaN when nothing is hit)
  double true_level = 0;          // level without read noise at the current step (0..512)
  double best_level = 0;          // true level at the best step (same spot)
  double mean_level_at_best = 0;  // mean_signal_level at the best step (no speckle)
  double velocity_range_mm_s_per_v = 1;
};

// Truth of a simulated vibrometer at the clock's current time; nullopt if `ldv` is not one.
std::optional<LdvTruth> ldv_truth(const Vibrometer& ldv);
// The same truth as if the focus motor stood at `focus_step` (a truth sweep for benchmarks). It
// uses the vibrometer's own seed: the simulated devices seed the LDV apart from the World, so a
// sweep through ldv_truth_for(world, ..., world.seed(), ...) sees another speckle realisation.
std::optional<LdvTruth> ldv_truth_at_step(const Vibrometer& ldv, int focus_step);
// The parameters a simulated vibrometer uses; nullopt if `ldv` is not one.
std::optional<LevelModelParams> ldv_model_params(const Vibrometer& ldv);

// The same truth for arbitrary PTU angles and focus step (no device needed).
LdvTruth ldv_truth_for(const World& world, const LevelModelParams& params, std::uint64_t seed,
                       double ptu_pan_rad, double ptu_tilt_rad, int focus_step, double time_s);

// Clean speech of one person as sound pressure (Pa) at 1 m from the mouth, `frames` samples at
// `sample_rate_hz` from device time start_s (zero where the person is silent). Empty if no such
// person or no speech file.
std::vector<float> clean_speech_pa_at_1m(const World& world, int person_id, double start_s,
                                         std::size_t frames, double sample_rate_hz = 48000);
// The same speech as it arrives at a point: 1/r spreading and r / 343 m/s delay from the mouth.
std::vector<float> clean_speech_pa_at(const World& world, int person_id,
                                      const Eigen::Vector3d& point_world, double start_s,
                                      std::size_t frames, double sample_rate_hz = 48000);

}  // namespace ldv::sim
