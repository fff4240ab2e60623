#include "ldv/sim/ldv_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "ldv_model_internal.h"

namespace ldv::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Fritsch-Carlson monotone cubic through (x_i, y_i), x strictly increasing.
double pchip(const std::vector<double>& x, const std::vector<double>& y, double xq) {
  const std::size_t n = x.size();
  if (n == 1) return y[0];
  std::vector<double> h(n - 1), delta(n - 1), m(n);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = x[i + 1] - x[i];
    delta[i] = (y[i + 1] - y[i]) / h[i];
  }
  m[0] = delta[0];
  m[n - 1] = delta[n - 2];
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (delta[i - 1] * delta[i] <= 0.0) {
      m[i] = 0.0;
    } else {
      // Weighted harmonic mean (Fritsch-Butland), keeps the interpolant monotone.
      const double w1 = 2.0 * h[i] + h[i - 1];
      const double w2 = h[i] + 2.0 * h[i - 1];
      m[i] = (w1 + w2) / (w1 / delta[i - 1] + w2 / delta[i]);
    }
  }
  if (xq <= x[0]) return y[0] + m[0] * (xq - x[0]);
  if (xq >= x[n - 1]) return y[n - 1] + m[n - 1] * (xq - x[n - 1]);
  const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), xq) - x.begin()) - 1;
  const double t = (xq - x[i]) / h[i];
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * y[i] + (t3 - 2 * t2 + t) * h[i] * m[i] +
         (-2 * t3 + 3 * t2) * y[i + 1] + (t3 - t2) * h[i] * m[i + 1];
}

double smooth(double t) {
  return t * t * (3.0 - 2.0 * t);
}

// A smooth Gaussian random field in 4D: N(0,1) values on the integer lattice, interpolated with
// smoothstep weights and renormalised so that the marginal is N(0,1) everywhere.
double value_noise4(std::uint64_t key, const std::array<double, 4>& p) {
  std::array<std::int64_t, 4> base{};
  std::array<double, 4> w{};
  for (int k = 0; k < 4; ++k) {
    const double f = std::floor(p[k]);
    base[k] = static_cast<std::int64_t>(f);
    w[k] = smooth(p[k] - f);
  }
  double sum = 0.0, sum_w2 = 0.0;
  for (int corner = 0; corner < 16; ++corner) {
    double weight = 1.0;
    std::uint64_t h = key;
    for (int k = 0; k < 4; ++k) {
      const bool up = (corner >> k) & 1;
      weight *= up ? w[k] : 1.0 - w[k];
      h = hash_combine(h, static_cast<std::uint64_t>(base[k] + (up ? 1 : 0)));
    }
    if (weight == 0.0) continue;
    sum += weight * hash_normal(h);
    sum_w2 += weight * weight;
  }
  return sum_w2 > 0.0 ? sum / std::sqrt(sum_w2) : 0.0;
}

std::int64_t cell(double v, double size) {
  return static_cast<std::int64_t>(std::floor(v / size));
}

}  // namespace

const std::vector<FocusPoint>& builtin_focus_table() {
  static const std::vector<FocusPoint> table{
      {2.13, 893}, {10, 2581}, {20, 2769},  {30, 2837},  {40, 2886},
      {60, 2912},  {80, 2931}, {120, 2939}, {140, 2957}, {200, 2962},
  };
  return table;
}

double true_best_focus_step(double distance_m) {
  return true_best_focus_step(distance_m, builtin_focus_table());
}

double true_best_focus_step(double distance_m, const std::vector<FocusPoint>& table_in) {
  const std::vector<FocusPoint>& table = table_in.empty() ? builtin_focus_table() : table_in;
  if (!(distance_m > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  // Interpolate in x = 1/D (increasing x = decreasing distance).
  std::vector<FocusPoint> sorted = table;
  std::sort(sorted.begin(), sorted.end(),
            [](const FocusPoint& a, const FocusPoint& b) { return a.distance_m > b.distance_m; });
  std::vector<double> x, y;
  for (const FocusPoint& p : sorted) {
    const double xi = 1.0 / p.distance_m;
    if (!x.empty() && xi <= x.back()) continue;  // duplicate distance
    x.push_back(xi);
    y.push_back(p.step);
  }
  const double s = pchip(x, y, 1.0 / distance_m);
  return std::clamp(s, double(kLdvMinStep), double(kLdvMaxStep));
}

LevelModelParams LevelModelParams::from_json(const std::string& json_text,
                                             const std::string& source) {
  LevelModelParams p;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(json_text.empty() ? std::string("{}") : json_text);
  } catch (const std::exception& e) {
    throw SceneError(source + ":devices.ldv: " + e.what());
  }
  if (!j.is_object()) throw SceneError(source + ":devices.ldv: must be an object");
  struct Key {
    const char* name;
    double* value;
    double min;
  };
  const Key keys[] = {
      {"full_scale", &p.full_scale, 1},
      {"focus_sigma_steps", &p.focus_sigma_steps, 0.1},
      {"focus_tail_fraction", &p.focus_tail_fraction, 0},
      {"focus_tail_halfwidth_steps", &p.focus_tail_halfwidth_steps, 0.1},
      {"diffuse_incidence_exponent", &p.diffuse_incidence_exponent, 0},
      {"retro_incidence_exponent", &p.retro_incidence_exponent, 0},
      {"speckle_sigma_diffuse", &p.speckle_sigma_diffuse, 0},
      {"speckle_sigma_retro", &p.speckle_sigma_retro, 0},
      {"speckle_focus_correlation_steps", &p.speckle_focus_correlation_steps, 0.1},
      {"secondary_min_offset_steps", &p.secondary_min_offset_steps, 0},
      {"secondary_max_offset_steps", &p.secondary_max_offset_steps, 0},
      {"secondary_min_relative_q", &p.secondary_min_relative_q, 0},
      {"secondary_max_relative_q", &p.secondary_max_relative_q, 0},
      {"secondary_patch_m", &p.secondary_patch_m, 1e-4},
      {"hene_period_m", &p.hene_period_m, 1e-3},
      {"hene_dip_depth", &p.hene_dip_depth, 0},
      {"hene_phase_m", &p.hene_phase_m, -1e9},
      {"read_noise_counts", &p.read_noise_counts, 0},
      {"wavelength_m", &p.wavelength_m, 1e-9},
      {"beam_radius_at_lens_m", &p.beam_radius_at_lens_m, 1e-5},
      {"noise_floor_full_level_m_s_rthz", &p.noise_floor_full_level_m_s_rthz, 0},
      {"noise_floor_exponent", &p.noise_floor_exponent, 0},
      {"decoder_noise_m_s_rthz_per_range", &p.decoder_noise_m_s_rthz_per_range, 0},
      {"adc_noise_v_rthz", &p.adc_noise_v_rthz, 0},
      {"spike_rate_at_zero_level_hz", &p.spike_rate_at_zero_level_hz, 0},
      {"spike_level_scale", &p.spike_level_scale, 1e-3},
      {"moving_events_per_diameter", &p.moving_events_per_diameter, 0},
      {"max_event_rate_hz", &p.max_event_rate_hz, 0},
      {"serial_round_trip_s", &p.serial_round_trip_s, 0},
      {"focus_motor_steps_per_s", &p.focus_motor_steps_per_s, 1},
      {"focus_settle_s", &p.focus_settle_s, 0},
      {"autofocus_full_sweep_s", &p.autofocus_full_sweep_s, 0.01},
      {"autofocus_sample_period_s", &p.autofocus_sample_period_s, 1e-4},
  };
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string where = source + ":devices.ldv." + it.key();
    if (it.key() == "hene_pattern") {
      if (!it->is_boolean()) throw SceneError(where + ": must be true or false");
      p.hene_pattern = it->get<bool>();
      continue;
    }
    if (it.key() == "max_secondary_peaks" || it.key() == "autofocus_medium_half_span_steps" ||
        it.key() == "autofocus_small_half_span_steps") {
      if (!it->is_number_integer() || it->get<int>() < 0)
        throw SceneError(where + ": must be a non-negative integer");
      const int v = it->get<int>();
      if (it.key() == "max_secondary_peaks") p.max_secondary_peaks = v;
      if (it.key() == "autofocus_medium_half_span_steps") p.autofocus_medium_half_span_steps = v;
      if (it.key() == "autofocus_small_half_span_steps") p.autofocus_small_half_span_steps = v;
      continue;
    }
    const Key* found = nullptr;
    for (const Key& k : keys)
      if (it.key() == k.name) found = &k;
    if (!found) throw SceneError(where + ": unknown key");
    if (!it->is_number()) throw SceneError(where + ": must be a number");
    const double v = it->get<double>();
    if (!std::isfinite(v) || v < found->min)
      throw SceneError(where + ": must be a finite number >= " + std::to_string(found->min));
    *found->value = v;
  }
  if (p.secondary_max_offset_steps < p.secondary_min_offset_steps)
    throw SceneError(source + ":devices.ldv.secondary_max_offset_steps: below the minimum");
  if (p.secondary_max_relative_q < p.secondary_min_relative_q)
    throw SceneError(source + ":devices.ldv.secondary_max_relative_q: below the minimum");
  if (p.hene_dip_depth > 1.0)
    throw SceneError(source + ":devices.ldv.hene_dip_depth: must be <= 1");
  return p;
}

LevelModelParams LevelModelParams::from_scene(const Scene& scene) {
  LevelModelParams p = from_json(scene.ldv_params_json,
                                 scene.file.empty() ? scene.name : scene.file.filename().string());
  p.focus_table = scene.ldv_focus_table;
  return p;
}

double focus_peak(double step_offset, const LevelModelParams& params) {
  const double g = std::exp(-0.5 * std::pow(step_offset / params.focus_sigma_steps, 2));
  const double l = 1.0 / (1.0 + std::pow(step_offset / params.focus_tail_halfwidth_steps, 2));
  return (1.0 - params.focus_tail_fraction) * g + params.focus_tail_fraction * l;
}

double hene_visibility(double distance_m, const LevelModelParams& params) {
  if (!params.hene_pattern) return 1.0;
  const double phase = 2.0 * kPi * (distance_m - params.hene_phase_m) / params.hene_period_m;
  return 1.0 - params.hene_dip_depth * 0.5 * (1.0 - std::cos(phase));
}

double best_focus_q(double distance_m, const SurfaceOptics& optics, double incidence_cos,
                    const LevelModelParams& params) {
  if (!(distance_m > 0.0)) return 0.0;
  const double c = std::clamp(std::abs(incidence_cos), 0.0, 1.0);
  const double e =
      optics.retro_reflective ? params.retro_incidence_exponent : params.diffuse_incidence_exponent;
  return optics.return_q_times_distance_m / distance_m * std::pow(c, e) *
         hene_visibility(distance_m, params);
}

double mean_signal_level(double distance_m, const SurfaceOptics& optics, double focus_step,
                         double incidence_cos, const LevelModelParams& params) {
  const double best = true_best_focus_step(distance_m, params.focus_table);
  if (!std::isfinite(best)) return 0.0;
  const double q = best_focus_q(distance_m, optics, incidence_cos, params) *
                   focus_peak(focus_step - best, params);
  return params.full_scale * (1.0 - std::exp(-q));
}

std::vector<SecondaryPeak> secondary_peaks(const SpotContext& spot,
                                           const LevelModelParams& params) {
  const double patch = params.secondary_patch_m;
  std::uint64_t h =
      hash_combine(spot.seed ^ 0x5ec0dULL, static_cast<std::uint64_t>(spot.surface_key));
  h = hash_combine(h, static_cast<std::uint64_t>(cell(spot.point_world.x(), patch)));
  h = hash_combine(h, static_cast<std::uint64_t>(cell(spot.point_world.y(), patch)));
  h = hash_combine(h, static_cast<std::uint64_t>(cell(spot.point_world.z(), patch)));
  std::vector<SecondaryPeak> peaks;
  const int n = params.max_secondary_peaks > 0
                    ? static_cast<int>(hash_combine(h, 1) % (params.max_secondary_peaks + 1))
                    : 0;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t hi = hash_combine(h, 100 + i);
    SecondaryPeak p;
    const double side = (hash_uniform(hash_combine(hi, 1)) < 0.5) ? -1.0 : 1.0;
    p.offset_steps =
        side * (params.secondary_min_offset_steps +
                hash_uniform(hash_combine(hi, 2)) *
                    (params.secondary_max_offset_steps - params.secondary_min_offset_steps));
    p.relative_q = params.secondary_min_relative_q +
                   hash_uniform(hash_combine(hi, 3)) *
                       (params.secondary_max_relative_q - params.secondary_min_relative_q);
    p.sigma_steps = 0.75 * params.focus_sigma_steps;
    peaks.push_back(p);
  }
  return peaks;
}

double speckle_factor(const SpotContext& spot, double distance_m, double focus_step,
                      bool retro_reflective, const LevelModelParams& params) {
  const double sigma = retro_reflective ? params.speckle_sigma_retro : params.speckle_sigma_diffuse;
  if (sigma <= 0.0) return 1.0;
  // Correlation length: one focused spot diameter (a new speckle realisation per diameter moved).
  const double d = std::max(spot_diameter_m(distance_m, 0.0, params), 1e-5);
  const std::array<double, 4> p{spot.point_world.x() / d, spot.point_world.y() / d,
                                spot.point_world.z() / d,
                                focus_step / params.speckle_focus_correlation_steps};
  const std::uint64_t key =
      hash_combine(spot.seed ^ 0x59ec1eULL, static_cast<std::uint64_t>(spot.surface_key));
  const double n = value_noise4(key, p);
  return std::exp(sigma * n - 0.5 * sigma * sigma);
}

double true_signal_level(double distance_m, const SurfaceOptics& optics, double focus_step,
                         double incidence_cos, const SpotContext& spot,
                         const LevelModelParams& params) {
  const double best = true_best_focus_step(distance_m, params.focus_table);
  if (!std::isfinite(best)) return 0.0;
  const double ds = focus_step - best;
  double shape = focus_peak(ds, params);
  for (const SecondaryPeak& s : secondary_peaks(spot, params))
    shape += s.relative_q * std::exp(-0.5 * std::pow((ds - s.offset_steps) / s.sigma_steps, 2));
  const double q = best_focus_q(distance_m, optics, incidence_cos, params) * shape *
                   speckle_factor(spot, distance_m, focus_step, optics.retro_reflective, params);
  return params.full_scale * (1.0 - std::exp(-q));
}

int quantise_level(double true_level, double noise, const LevelModelParams& params) {
  const double v = true_level + params.read_noise_counts * noise;
  return static_cast<int>(std::clamp(std::lround(v), 0L, std::lround(params.full_scale)));
}

double spot_diameter_m(double distance_m, double step_offset, const LevelModelParams& params) {
  const double d0 =
      2.0 * params.wavelength_m * std::max(distance_m, 0.0) / (kPi * params.beam_radius_at_lens_m);
  const double x = step_offset / (2.5 * params.focus_sigma_steps);
  return d0 * std::sqrt(1.0 + 3.0 * x * x);
}

double velocity_noise_density(double level, double range_mm_s_per_v,
                              const LevelModelParams& params) {
  const double l = std::clamp(level, 1.0, params.full_scale);
  const double optical = params.noise_floor_full_level_m_s_rthz *
                         std::pow(params.full_scale / l, params.noise_floor_exponent);
  const double decoder = params.decoder_noise_m_s_rthz_per_range * std::max(range_mm_s_per_v, 0.0);
  return std::sqrt(optical * optical + decoder * decoder);
}

double speckle_event_rate_hz(double level, double spot_speed_m_s, double spot_diameter,
                             const LevelModelParams& params) {
  double rate = params.spike_rate_at_zero_level_hz *
                std::exp(-std::max(level, 0.0) / params.spike_level_scale);
  if (spot_diameter > 0.0)
    rate += params.moving_events_per_diameter * std::abs(spot_speed_m_s) / spot_diameter;
  return std::min(rate, params.max_event_rate_hz);
}

}  // namespace ldv::sim
