// The simulated OFV-5000 controller: serial-command timing, the focus motor, the built-in
// autofocus and the signal level (model in ldv_model.cpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "ldv_model_internal.h"
#include "sim_ldv_internal.h"

namespace ldv::sim {

int surface_key(const BeamHit& hit) {
  if (hit.person_id >= 0) return kPersonIdBase + hit.person_id;
  return hit.surface_id;
}

double true_level_for_hit(const BeamHit& hit, double focus_step, std::uint64_t seed,
                          const LevelModelParams& params) {
  if (!hit.hit || !(hit.distance_m > 0.0)) return 0.0;
  const SpotContext spot{seed, surface_key(hit), hit.point_world};
  return true_signal_level(hit.distance_m, hit.optics, focus_step, hit.incidence_cos, spot, params);
}

SimVibrometer::SimVibrometer(std::shared_ptr<World> world, std::shared_ptr<Clock> clock,
                             std::uint64_t seed, LevelModelParams params)
    : world_(std::move(world)), clock_(std::move(clock)), seed_(seed), params_(std::move(params)) {
  const BeamState s = world_->beam_state_at(clock_->now_s());
  focus_step_ = std::clamp(s.focus_step, kLdvMinStep, kLdvMaxStep);
  motion_from_step_ = focus_step_;
  laser_on_ = s.laser_on;
}

void SimVibrometer::round_trip() {
  // Command out, controller turnaround, reply back: 115200 baud lines of ~30 characters plus the
  // controller's processing (NOTES 7). Counted for the benchmarks.
  {
    std::lock_guard lock(state_mutex_);
    ++commands_;
  }
  clock_->sleep_for(params_.serial_round_trip_s);
  std::lock_guard lock(state_mutex_);
  update_locked(clock_->now_s());
}

double SimVibrometer::position_locked(double t) const {
  if (search_ && t < search_->t_found) {
    const Search& s = *search_;
    auto lerp = [](double a, double b, double t0, double t1, double tt) {
      if (t1 <= t0) return b;
      return a + (b - a) * std::clamp((tt - t0) / (t1 - t0), 0.0, 1.0);
    };
    if (t < s.t_sweep_begin)
      return lerp(s.from_step, s.sweep_begin_step, s.t_start, s.t_sweep_begin, t);
    if (t < s.t_sweep_end)
      return lerp(s.sweep_begin_step, s.sweep_end_step, s.t_sweep_begin, s.t_sweep_end, t);
    return lerp(s.sweep_end_step, s.result_step, s.t_sweep_end, s.t_return_end, t);
  }
  if (t < motion_end_s_ && motion_end_s_ > motion_start_s_) {
    const double u =
        std::clamp((t - motion_start_s_) / (motion_end_s_ - motion_start_s_), 0.0, 1.0);
    return motion_from_step_ + (focus_step_ - motion_from_step_) * u;
  }
  return focus_step_;
}

double SimVibrometer::focus_position_at(double time_s) const {
  std::lock_guard lock(state_mutex_);
  return position_locked(time_s);
}

double SimVibrometer::range_mm_s_per_v() const {
  std::lock_guard lock(state_mutex_);
  return range_mm_s_per_v_;
}

bool SimVibrometer::laser_state() const {
  std::lock_guard lock(state_mutex_);
  return laser_on_;
}

void SimVibrometer::update_locked(double now_s) {
  if (search_) {
    world_->set_focus_step(static_cast<int>(std::lround(position_locked(now_s))));
    if (now_s >= search_->t_found) {
      focus_step_ = search_->result_step;
      motion_from_step_ = focus_step_;
      motion_start_s_ = motion_end_s_ = search_->t_found;
      last_state_ = search_->failed ? AutofocusState::failed : AutofocusState::found;
      search_.reset();
      world_->set_focus_step(static_cast<int>(focus_step_));
    }
  }
}

int SimVibrometer::read_level_locked(double time_s, double focus_step,
                                     std::uint64_t noise_key) const {
  if (!laser_on_) return 0;
  const BeamHit hit = world_->trace_beam_at(time_s);
  const double level = true_level_for_hit(hit, focus_step, seed_, params_);
  return quantise_level(level, hash_normal(hash_combine(seed_ ^ 0x1e7e1ULL, noise_key)), params_);
}

Result<FocusRange> SimVibrometer::focus_range() {
  std::lock_guard line(line_mutex_);
  round_trip();  // GetDevInfo,SensorHead,0,Focus -> min,max
  return FocusRange{kLdvMinStep, kLdvMaxStep};
}

Result<int> SimVibrometer::focus_step() {
  std::lock_guard line(line_mutex_);
  round_trip();  // Get,SensorHead,0,Focus
  std::lock_guard lock(state_mutex_);
  return static_cast<int>(std::lround(position_locked(clock_->now_s())));
}

Status SimVibrometer::set_focus_step(int step) {
  if (step < kLdvMinStep || step > kLdvMaxStep)
    return {StatusCode::out_of_range, "focus step " + std::to_string(step) + " outside " +
                                          std::to_string(kLdvMinStep) + ".." +
                                          std::to_string(kLdvMaxStep)};
  std::lock_guard line(line_mutex_);
  round_trip();  // Set,SensorHead,0,Focus,n
  double arrive_s = 0;
  {
    std::lock_guard lock(state_mutex_);
    if (search_) return {StatusCode::busy, "autofocus search in progress"};
    const double now = clock_->now_s();
    motion_from_step_ = position_locked(now);
    motion_start_s_ = now;
    // Motor travel at constant speed, then the lens settles.
    motion_end_s_ = now + std::abs(step - motion_from_step_) / params_.focus_motor_steps_per_s;
    focus_step_ = step;
    arrive_s = motion_end_s_ + params_.focus_settle_s;
  }
  clock_->sleep_until(arrive_s);
  world_->set_focus_step(step);
  return {};
}

Status SimVibrometer::start_search_locked(int min_step, int max_step) {
  const double now = clock_->now_s();
  const double cur = position_locked(now);
  Search s;
  s.t_start = now;
  s.from_step = cur;
  // Sweep from the nearer end of the span to the farther one.
  const bool upward = std::abs(cur - min_step) <= std::abs(cur - max_step);
  s.sweep_begin_step = upward ? min_step : max_step;
  s.sweep_end_step = upward ? max_step : min_step;
  const double v_fast = params_.focus_motor_steps_per_s;
  s.t_sweep_begin = now + std::abs(cur - s.sweep_begin_step) / v_fast;
  const double span = std::abs(s.sweep_end_step - s.sweep_begin_step);
  const double sweep_s = params_.autofocus_full_sweep_s * span / (kLdvMaxStep - kLdvMinStep);
  s.t_sweep_end = s.t_sweep_begin + sweep_s;
  // The device samples the level while the motor sweeps; it keeps the best sample. A plateau of
  // equal maxima (a saturated 512 on retro tape) gives its middle.
  const int n =
      std::max(2, static_cast<int>(std::ceil(sweep_s / params_.autofocus_sample_period_s)) + 1);
  const std::uint64_t search_id = ++searches_;
  int best_level = -1, run_start = -1, best_run_len = 0, best_run_start = 0, cur_run = 0;
  std::vector<double> steps(n);
  for (int k = 0; k < n; ++k) {
    const double u = static_cast<double>(k) / (n - 1);
    const double t = s.t_sweep_begin + u * sweep_s;
    steps[k] = s.sweep_begin_step + u * (s.sweep_end_step - s.sweep_begin_step);
    const int level = read_level_locked(
        t, steps[k], hash_combine(0xaf000000ULL + search_id, static_cast<std::uint64_t>(k)));
    if (level > best_level) {
      best_level = level;
      run_start = k;
      cur_run = 1;
      best_run_len = 1;
      best_run_start = k;
    } else if (level == best_level && run_start >= 0 && k == run_start + cur_run) {
      ++cur_run;
      if (cur_run > best_run_len) {
        best_run_len = cur_run;
        best_run_start = run_start;
      }
    } else if (level == best_level) {
      run_start = k;
      cur_run = 1;
    }
  }
  s.failed = best_level <= 0;  // no signal anywhere (laser off, sky)
  const double best_step = s.failed ? cur : steps[best_run_start + (best_run_len - 1) / 2];
  s.result_step = std::clamp(static_cast<int>(std::lround(best_step)), kLdvMinStep, kLdvMaxStep);
  s.t_return_end = s.t_sweep_end + std::abs(s.sweep_end_step - s.result_step) / v_fast;
  s.t_found = s.t_return_end + params_.focus_settle_s;
  search_ = s;
  last_state_ = AutofocusState::searching;
  return {};
}

Status SimVibrometer::start_autofocus(AutofocusSpan span) {
  std::lock_guard line(line_mutex_);
  round_trip();  // Set,SensorHead,0,AutoFocusSpan,Full|Medium|Small
  round_trip();  // Set,SensorHead,0,AutoFocus,Search
  std::lock_guard lock(state_mutex_);
  if (search_) return {StatusCode::busy, "autofocus search in progress"};
  int lo = kLdvMinStep, hi = kLdvMaxStep;
  if (span != AutofocusSpan::full) {
    const int half = span == AutofocusSpan::medium ? params_.autofocus_medium_half_span_steps
                                                   : params_.autofocus_small_half_span_steps;
    const int cur = static_cast<int>(std::lround(position_locked(clock_->now_s())));
    lo = std::max(kLdvMinStep, cur - half);
    hi = std::min(kLdvMaxStep, cur + half);
  }
  return start_search_locked(lo, hi);
}

Status SimVibrometer::start_autofocus_area(int min_step, int max_step) {
  if (min_step < kLdvMinStep || max_step > kLdvMaxStep || min_step >= max_step)
    return {StatusCode::out_of_range,
            "autofocus area " + std::to_string(min_step) + ".." + std::to_string(max_step) +
                " not inside " + std::to_string(kLdvMinStep) + ".." + std::to_string(kLdvMaxStep)};
  std::lock_guard line(line_mutex_);
  round_trip();  // Set,SensorHead,0,AutoFocusArea,min,max
  round_trip();  // Set,SensorHead,0,AutoFocus,Search
  std::lock_guard lock(state_mutex_);
  if (search_) return {StatusCode::busy, "autofocus search in progress"};
  return start_search_locked(min_step, max_step);
}

Result<AutofocusStatus> SimVibrometer::autofocus_status() {
  std::lock_guard line(line_mutex_);
  round_trip();  // Get,SensorHead,0,AutoFocusResult
  std::lock_guard lock(state_mutex_);
  AutofocusStatus st;
  st.state = last_state_;
  if (search_) {
    const double now = clock_->now_s();
    st.progress =
        std::clamp((now - search_->t_start) / (search_->t_found - search_->t_start), 0.0, 1.0);
  } else if (last_state_ == AutofocusState::found || last_state_ == AutofocusState::failed) {
    st.progress = 1.0;
  }
  return st;
}

Result<int> SimVibrometer::signal_level() {
  std::lock_guard line(line_mutex_);
  round_trip();  // Get,SignalLevel,0,Value
  std::lock_guard lock(state_mutex_);
  const double now = clock_->now_s();
  return read_level_locked(now, position_locked(now), ++readings_);
}

Result<int> SimVibrometer::signal_level_full_scale() {
  std::lock_guard line(line_mutex_);
  round_trip();  // GetDevInfo,SignalLevel,0,Range
  return static_cast<int>(std::lround(params_.full_scale));
}

Status SimVibrometer::set_laser(bool on) {
  std::lock_guard line(line_mutex_);
  round_trip();  // Set,SensorHead,0,Laser,0|1
  {
    std::lock_guard lock(state_mutex_);
    laser_on_ = on;
  }
  world_->set_laser(on);
  return {};
}

Result<bool> SimVibrometer::laser_on() {
  std::lock_guard line(line_mutex_);
  round_trip();
  return laser_state();
}

Status SimVibrometer::set_velocity_range(double mm_s_per_v) {
  constexpr double kRanges[] = {1, 2, 10, 50};
  if (std::find(std::begin(kRanges), std::end(kRanges), mm_s_per_v) == std::end(kRanges))
    return {StatusCode::out_of_range, "velocity range " + std::to_string(mm_s_per_v) +
                                          " mm/s/V: the decoder has 1, 2, 10, 50"};
  std::lock_guard line(line_mutex_);
  round_trip();  // Set,VeloDec,0,Range,<n>mm/s/V
  std::lock_guard lock(state_mutex_);
  range_mm_s_per_v_ = mm_s_per_v;
  return {};
}

Result<double> SimVibrometer::velocity_range() {
  std::lock_guard line(line_mutex_);
  round_trip();
  return range_mm_s_per_v();
}

std::uint64_t SimVibrometer::commands_sent() const {
  std::lock_guard lock(state_mutex_);
  return commands_;
}

// ---- factories and truth ----------------------------------------------------------------------

std::shared_ptr<Vibrometer> make_sim_vibrometer(std::shared_ptr<World> world,
                                                std::shared_ptr<Clock> clock, std::uint64_t seed) {
  LevelModelParams params = LevelModelParams::from_scene(world->scene());
  return make_sim_vibrometer(std::move(world), std::move(clock), seed, params);
}

std::shared_ptr<Vibrometer> make_sim_vibrometer(std::shared_ptr<World> world,
                                                std::shared_ptr<Clock> clock, std::uint64_t seed,
                                                const LevelModelParams& params) {
  return std::make_shared<SimVibrometer>(std::move(world), std::move(clock), seed, params);
}

LdvTruth ldv_truth_for(const World& world, const LevelModelParams& params, std::uint64_t seed,
                       double ptu_pan_rad, double ptu_tilt_rad, int focus_step, double time_s) {
  LdvTruth t;
  t.hit = world.trace_beam(ptu_pan_rad, ptu_tilt_rad, time_s);
  t.focus_step = focus_step;
  t.laser_on = true;
  t.best_focus_step = std::numeric_limits<double>::quiet_NaN();
  if (t.hit.hit) {
    t.distance_m = t.hit.distance_m;
    t.best_focus_step = true_best_focus_step(t.distance_m, params.focus_table);
    t.true_level = true_level_for_hit(t.hit, focus_step, seed, params);
    t.best_level = true_level_for_hit(t.hit, t.best_focus_step, seed, params);
    t.mean_level_at_best = mean_signal_level(t.distance_m, t.hit.optics, t.best_focus_step,
                                             t.hit.incidence_cos, params);
  }
  return t;
}

namespace {

LdvTruth truth_at(const SimVibrometer* sim, double now, int step) {
  const BeamState state = sim->world()->beam_state_at(now);
  LdvTruth t = ldv_truth_for(*sim->world(), sim->params(), sim->seed(), state.ptu.pan_rad,
                             state.ptu.tilt_rad, step, now);
  t.hit = sim->world()->trace_beam_at(now);
  t.laser_on = sim->laser_state();
  if (!t.laser_on) t.true_level = 0;
  t.velocity_range_mm_s_per_v = sim->range_mm_s_per_v();
  return t;
}

}  // namespace

std::optional<LdvTruth> ldv_truth(const Vibrometer& ldv) {
  const auto* sim = dynamic_cast<const SimVibrometer*>(&ldv);
  if (!sim) return std::nullopt;
  const double now = sim->clock()->now_s();
  return truth_at(sim, now, static_cast<int>(std::lround(sim->focus_position_at(now))));
}

std::optional<LdvTruth> ldv_truth_at_step(const Vibrometer& ldv, int focus_step) {
  const auto* sim = dynamic_cast<const SimVibrometer*>(&ldv);
  if (!sim) return std::nullopt;
  return truth_at(sim, sim->clock()->now_s(), focus_step);
}

std::optional<LevelModelParams> ldv_model_params(const Vibrometer& ldv) {
  const auto* sim = dynamic_cast<const SimVibrometer*>(&ldv);
  if (!sim) return std::nullopt;
  return sim->params();
}

}  // namespace ldv::sim
