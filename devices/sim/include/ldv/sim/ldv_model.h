#pragma once
// The simulated LDV's optics as pure functions (NOTES sections 4-5), unit-testable without a
// World: the true best-focus law, the mean signal level against distance, surface and focus step,
// speckle fading, secondary focus peaks, the HeNe cavity pattern and the velocity noise floor.
//
// The level model works in the power domain: q is proportional to the light the LDV collects
// (q = q*D / D at best focus; NOTES 5), defocus, speckle and the HeNe pattern scale q, and the
// level indicator compresses it as full_scale * (1 - exp(-q)). So retro tape at 10 m saturates at
// 512 over a few steps around best focus (Table 2 prints 512 up to 40 m), while untreated surfaces
// (q ~ 0.03 at 30 m) read in the linear part (11-21 in Table 4).
// Everything here is the simulator's truth: the engine never calls it.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "ldv/sim/scene.h"

namespace ldv::sim {

constexpr int kLdvFullScale = 512;  // the paper's 0..512 level (NOTES 7: read it, do not assume)
constexpr int kLdvMinStep = 0;      // OFV-505 focus steps 0..3300
constexpr int kLdvMaxStep = 3300;

// Table 2's built-in-focus steps on retro tape (10-140 m) plus Fig. 4's end points
// (2.13 m -> 893, 200 m -> 2962), sorted by distance.
const std::vector<FocusPoint>& builtin_focus_table();

// True best focus step: a monotone cubic (Fritsch-Carlson) interpolation in 1/D through the table
// (empty: builtin_focus_table()). Beyond the table's end points it extrapolates linearly in 1/D
// with the end segment's slope, clamped to kLdvMinStep..kLdvMaxStep. Not eq. 13: a real lens does
// not follow eq. 12 exactly, and the engine must live with its own fit's error (NOTES 4).
double true_best_focus_step(double distance_m);
double true_best_focus_step(double distance_m, const std::vector<FocusPoint>& table);

// A weak extra maximum of the level against the focus step (internal reflections, the speckle
// structure of the spot): why the built-in focus can be fooled (paper, Section IV.B).
struct SecondaryPeak {
  double offset_steps = 40;  // from the true best step
  double relative_q = 0.15;  // its q relative to the main peak's
  double sigma_steps = 3.0;
};

// Parameters of the level and noise model. Defaults reproduce NOTES 4-5; a scene file may
// override any of them in "devices.ldv" (from_json).
struct LevelModelParams {
  double full_scale = kLdvFullScale;
  std::vector<FocusPoint> focus_table;  // empty: builtin_focus_table()

  // Focus peak in q: a Gaussian core plus a small Lorentzian tail (the defocused spot still
  // returns some light). Width in steps nearly constant with distance (NOTES 5: the depth of
  // focus and 1/(dS/dD) both grow like D^2), falling off within about +-10 steps (Fig. 5).
  double focus_sigma_steps = 4.0;
  double focus_tail_fraction = 0.03;
  double focus_tail_halfwidth_steps = 40.0;

  // Incidence: a diffuse (Lambertian) return falls like cos; retro tape hardly cares.
  double diffuse_incidence_exponent = 1.0;
  double retro_incidence_exponent = 0.2;

  // Speckle: log-normal factor on q, a new realisation when the spot moves by about one spot
  // diameter, or the focus by about speckle_focus_correlation_steps (the spot size changes).
  // The level meter smooths the return, so fading is milder than fully developed speckle: Table
  // 4's nine untreated readings all lie in 11-21 although their q*D alone spans 0.7-1.3, which
  // bounds the spread to about +-20 %. Retro tape (glass beads) returns a steadier signal: Table
  // 2's 60-140 m levels lie within 2 % of 512 (1 - exp(-186 / D)).
  double speckle_sigma_diffuse = 0.20;
  double speckle_sigma_retro = 0.02;
  double speckle_focus_correlation_steps = 15.0;

  // Secondary peaks: up to this many per surface patch, drawn from the seed and the hit position.
  int max_secondary_peaks = 2;
  double secondary_min_offset_steps = 25.0;
  double secondary_max_offset_steps = 90.0;
  double secondary_min_relative_q = 0.05;
  double secondary_max_relative_q = 0.5;
  double secondary_patch_m = 0.25;  // secondary peaks are the same within such a patch

  // HeNe cavity pattern: the return is strongest when the stand-off distance is a multiple of
  // 204 mm (public PSV-500 manual) and dips in between. Off unless the scene asks for it.
  bool hene_pattern = false;
  double hene_period_m = 0.204;
  double hene_dip_depth = 0.4;  // fraction of q lost at the worst stand-off
  double hene_phase_m = 0.0;    // stand-off of a maximum

  // Read noise of the level indicator (counts, before quantisation to integers).
  double read_noise_counts = 0.6;

  // Beam: focused spot diameter ~ 2 lambda D / (pi w_lens), growing with defocus.
  double wavelength_m = 633e-9;
  double beam_radius_at_lens_m = 0.004;

  // Velocity noise floor (amplitude spectral density, white): 0.02 um/s/sqrt(Hz) on retro tape
  // at full level (the paper's "best resolution 0.02 um/s", Polytec's VD-09 figure per
  // sqrt(Hz)), rising as (full_scale / level)^exponent: about 1 um/s/sqrt(Hz) at level 11-21
  // (untreated surfaces at 30 m, paper: "on the order of 1.0 um/s").
  double noise_floor_full_level_m_s_rthz = 0.02e-6;
  double noise_floor_exponent = 1.1;
  // The decoder's own noise grows with its range (mm/s/V): this much per mm/s/V.
  double decoder_noise_m_s_rthz_per_range = 0.005e-6;
  // Sound card / ADC input noise in volts per sqrt(Hz).
  double adc_noise_v_rthz = 2e-6;

  // Speckle spikes and dropouts of the velocity output: events per second at rest,
  // spike_rate_at_zero_level * exp(-level / spike_level_scale), plus while the spot moves
  // moving_events_per_diameter per spot diameter travelled (capped).
  double spike_rate_at_zero_level_hz = 30.0;
  double spike_level_scale = 6.0;
  double moving_events_per_diameter = 0.5;
  double max_event_rate_hz = 2000.0;

  // Device timing (OFV-5000 over RS-232 at 115200 baud, OFV-505 focus motor).
  double serial_round_trip_s = 0.015;
  double focus_motor_steps_per_s = 4000.0;
  double focus_settle_s = 0.03;
  // Built-in autofocus: sweep of the full range (Table 2: "built-in focus always 15 s").
  double autofocus_full_sweep_s = 14.2;
  double autofocus_sample_period_s = 0.004;  // ~1 step apart
  int autofocus_medium_half_span_steps = 400;
  int autofocus_small_half_span_steps = 100;

  // Reads "devices.ldv" of a scene file (a JSON object; unknown keys are errors). Throws
  // SceneError("<source>:devices.ldv.<key>: message").
  static LevelModelParams from_json(const std::string& json_text,
                                    const std::string& source = "scene");
  // The scene's parameters: its ldv_params_json plus its ldv_focus_table.
  static LevelModelParams from_scene(const Scene& scene);
};

// Main focus peak in q, 1 at step_offset 0 (step minus true best step).
double focus_peak(double step_offset, const LevelModelParams& params);

// HeNe visibility factor on q (1 when the pattern is off).
double hene_visibility(double distance_m, const LevelModelParams& params);

// q at best focus: q*D / D, with incidence and HeNe pattern; 0 for D <= 0.
double best_focus_q(double distance_m, const SurfaceOptics& optics, double incidence_cos,
                    const LevelModelParams& params);

// Mean signal level before speckle, secondary peaks and read noise (not quantised).
double mean_signal_level(double distance_m, const SurfaceOptics& optics, double focus_step,
                         double incidence_cos, const LevelModelParams& params);

// Where the level is evaluated, for the seeded parts (speckle, secondary peaks).
struct SpotContext {
  std::uint64_t seed = 0;
  int surface_key = 0;  // surface id, kBoardId or kPersonIdBase + person id
  Eigen::Vector3d point_world = Eigen::Vector3d::Zero();
};

// The secondary peaks at this spot (deterministic in seed, surface and patch).
std::vector<SecondaryPeak> secondary_peaks(const SpotContext& spot, const LevelModelParams& params);

// Log-normal speckle factor on q, mean 1; a smooth random field of the hit point (correlation
// length one focused spot diameter) and of the focus step.
double speckle_factor(const SpotContext& spot, double distance_m, double focus_step,
                      bool retro_reflective, const LevelModelParams& params);

// The true level: everything but the read noise and the quantisation (0..full_scale).
double true_signal_level(double distance_m, const SurfaceOptics& optics, double focus_step,
                         double incidence_cos, const SpotContext& spot,
                         const LevelModelParams& params);

// A reading: true level + read noise, rounded and clamped to 0..full_scale. `noise` is a
// standard normal draw.
int quantise_level(double true_level, double noise, const LevelModelParams& params);

// Beam diameter on the target: focused spot 2 lambda D / (pi w_lens), widened by defocus so that
// the spot doubles about 2.5 focus_sigma_steps from best focus.
double spot_diameter_m(double distance_m, double step_offset, const LevelModelParams& params);

// Velocity noise floor (m/s per sqrt(Hz)) at this level and decoder range.
double velocity_noise_density(double level, double range_mm_s_per_v,
                              const LevelModelParams& params);

// Rate (1/s) of speckle spikes and dropouts at this level, spot speed and spot diameter.
double speckle_event_rate_hz(double level, double spot_speed_m_s, double spot_diameter,
                             const LevelModelParams& params);

}  // namespace ldv::sim
