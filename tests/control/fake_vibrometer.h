#pragma once
// A small stand-in LDV controller for the focus tests: a peaked level-vs-step curve with an
// optional secondary peak, a HeNe-dip factor that scales the whole curve, clipping at full scale,
// read noise, and device delays spent on a FastClock. Not a simulator: only what focusing sees.
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "ldv/devices/clock.h"
#include "ldv/devices/vibrometer.h"

namespace ldv::control::test {

struct FakeCurve {
  double best_step = 2800;
  double peak_level = 400;      // unclipped level at best focus (may exceed full scale)
  double width_steps = 7;       // Gaussian sigma in steps (falls off within about +-10 steps)
  double secondary_offset = 0;  // 0: none
  double secondary_ratio = 0.0;
  double secondary_width = 5;
  double dip_factor = 1.0;  // HeNe cavity dip: scales the whole curve
  double background = 0.5;  // level far from focus
  double read_noise = 0.0;  // sigma of additive read noise (counts)
};

class FakeVibrometer final : public Vibrometer {
 public:
  FakeVibrometer(std::shared_ptr<FastClock> clock, FakeCurve curve, unsigned seed = 1)
      : clock_(std::move(clock)), curve_(curve), rng_(seed) {}

  double true_level(double step) const {
    auto g = [](double x, double w) { return std::exp(-0.5 * x * x / (w * w)); };
    double l = curve_.peak_level * g(step - curve_.best_step, curve_.width_steps);
    if (curve_.secondary_offset != 0)
      l += curve_.peak_level * curve_.secondary_ratio *
           g(step - curve_.best_step - curve_.secondary_offset, curve_.secondary_width);
    return curve_.dip_factor * l + curve_.background;
  }
  int clipped(double level) const {
    return std::clamp(static_cast<int>(std::lround(level)), 0, kFullScale);
  }

  std::string name() const override { return "fake-ldv"; }
  Result<FocusRange> focus_range() override {
    ++commands_;
    spend(0.004);
    return FocusRange{0, 3300};
  }
  Result<int> focus_step() override {
    ++commands_;
    spend(0.004);
    return step_;
  }
  Status set_focus_step(int step) override {
    ++commands_;
    if (step < 0 || step > 3300) return {StatusCode::out_of_range, "focus step"};
    spend(0.008 + 2e-5 * std::abs(step - step_));  // round trip, then motor travel
    step_ = step;
    return {};
  }
  Status start_autofocus(AutofocusSpan) override { return start_autofocus_area(0, 3300); }
  // Like the OFV-5000: the motor sweeps the area at the full-range sweep's rate (15 s for 3300
  // steps) and the device returns to the step with the highest level it saw.
  Status start_autofocus_area(int lo, int hi) override {
    ++commands_;
    spend(0.008);
    af_done_at_ = clock_->now_s() + (hi - lo) * (15.0 / 3300.0) + 0.03;
    int best = lo;
    double best_l = -1;
    for (int s = lo; s <= hi; ++s) {
      const double l = clipped(true_level(s));
      if (l > best_l) best_l = l, best = s;
    }
    af_result_ = best;
    return {};
  }
  Result<AutofocusStatus> autofocus_status() override {
    ++commands_;
    spend(0.004);
    if (af_done_at_ < 0) return AutofocusStatus{};
    if (clock_->now_s() < af_done_at_) return AutofocusStatus{AutofocusState::searching, 0.5};
    step_ = af_result_;
    af_done_at_ = -1;
    return AutofocusStatus{AutofocusState::found, 1.0};
  }
  Result<int> signal_level() override {
    ++commands_;
    spend(0.006);
    std::normal_distribution<double> n(0.0, curve_.read_noise);
    return clipped(true_level(step_) + (curve_.read_noise > 0 ? n(rng_) : 0.0));
  }
  Result<int> signal_level_full_scale() override {
    ++commands_;
    spend(0.004);
    return kFullScale;
  }
  Status set_laser(bool on) override {
    ++commands_;
    laser_ = on;
    return {};
  }
  Result<bool> laser_on() override { return laser_; }
  Status set_velocity_range(double r) override {
    ++commands_;
    range_ = r;
    return {};
  }
  Result<double> velocity_range() override { return range_; }
  std::uint64_t commands_sent() const override { return commands_; }

  static constexpr int kFullScale = 512;

 private:
  void spend(double dt) { clock_->sleep_for(dt); }
  std::shared_ptr<FastClock> clock_;
  FakeCurve curve_;
  std::mt19937 rng_;
  int step_ = 1500;
  bool laser_ = true;
  double range_ = 1.0;
  double af_done_at_ = -1;
  int af_result_ = 0;
  std::uint64_t commands_ = 0;
};

// The full sweep's best (centre of the top run, as the benches define it) and its level.
inline std::pair<int, int> sweep_best(const FakeVibrometer& v) {
  int best_level = -1;
  int first = 0, last = 0;
  for (int s = 0; s <= 3300; ++s) {
    const int l = v.clipped(v.true_level(s));
    if (l > best_level)
      best_level = l, first = last = s;
    else if (l == best_level && last == s - 1)
      last = s;
  }
  return {(first + last) / 2, best_level};
}

}  // namespace ldv::control::test
