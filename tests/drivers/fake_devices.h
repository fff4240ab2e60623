#pragma once
// Small deterministic stand-ins for the devices/core interfaces, so the emulators can be tested
// without the simulator (the simulator-backed runs are in test_factory.cpp).
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "ldv/devices/clock.h"
#include "ldv/devices/pan_tilt_unit.h"
#include "ldv/devices/ptz_camera.h"
#include "ldv/devices/vibrometer.h"

namespace ldv::drivers::testing {

inline double deg(double d) {
  return d * std::numbers::pi / 180.0;
}

class FakePtu final : public PanTiltUnit {
 public:
  explicit FakePtu(std::shared_ptr<Clock> clock) : clock_(std::move(clock)) {}
  PtuLimits lim{-2.7, 2.7, -0.8, 0.5, deg(0.013), deg(0.013), 1.0};
  std::string name() const override { return "fake PTU"; }
  Result<PtuLimits> limits() override { return lim; }
  Status move_to(double p, double t) override {
    if (p < lim.pan_min_rad || p > lim.pan_max_rad || t < lim.tilt_min_rad || t > lim.tilt_max_rad)
      return {StatusCode::out_of_range, "fake PTU: beyond limits"};
    const double travel = std::max(std::abs(p - pan_), std::abs(t - tilt_));
    pan_ = p;
    tilt_ = t;
    busy_until_ = std::max(busy_until_, clock_->now_s() + travel / speed_);
    ++moves;
    return {};
  }
  Status move_by(double dp, double dt) override { return move_to(pan_ + dp, tilt_ + dt); }
  Status set_speed(double p, double) override {
    speed_ = p;
    return {};
  }
  Status await_motion(double) override {
    clock_->sleep_until(busy_until_);
    return {};
  }
  Status halt() override { return {}; }
  Result<geom::PanTilt> position() override { return geom::PanTilt{pan_, tilt_}; }
  int moves = 0;

 private:
  std::shared_ptr<Clock> clock_;
  double pan_ = 0, tilt_ = 0, speed_ = 1.0, busy_until_ = 0;
};

class FakeCamera final : public PtzCamera {
 public:
  explicit FakeCamera(std::shared_ptr<Clock> clock) : clock_(std::move(clock)) {}
  std::string name() const override { return "fake camera"; }
  Result<CameraFrame> grab(double) override {
    clock_->sleep_for(1.0 / 30.0);
    CameraFrame f;
    f.image_bgr = cv::Mat(48, 64, CV_8UC3, cv::Scalar(10, 20, 30));
    f.device_time_s = clock_->now_s();
    f.sequence = seq_++;
    return f;
  }
  Status move_to(double p, double t) override {
    pos_.pan_rad = p;
    pos_.tilt_rad = t;
    return {};
  }
  Status set_zoom(int z) override {
    if (Status s = start_zoom(z); !s.ok()) return s;
    return await_zoom();
  }
  // The lens travels at a constant speed in device time (instantly unless set_zoom_travel_s).
  Status start_zoom(int z) override {
    zoom_from_ = zoom_now();
    zoom_to_ = z;
    zoom_start_s_ = clock_->now_s();
    zoom_end_s_ = zoom_start_s_ + full_travel_s_ * std::abs(z - zoom_from_) / 16384.0;
    return {};
  }
  Status await_zoom(double timeout_s = 10.0) override {
    if (zoom_end_s_ > clock_->now_s() + timeout_s) {
      clock_->sleep_for(timeout_s);
      return {StatusCode::timeout, "fake camera: zoom still travelling"};
    }
    clock_->sleep_until(zoom_end_s_);
    return {};
  }
  Result<PtzPosition> position() override {
    PtzPosition p = pos_;
    p.zoom_position = zoom_now();
    return p;
  }
  Result<PtzLimits> limits() override {
    PtzLimits l;
    l.width_px = 64;
    l.height_px = 48;
    return l;
  }
  void set_zoom_travel_s(double full_range_s) { full_travel_s_ = full_range_s; }

 private:
  int zoom_now() const {
    const double t = clock_->now_s();
    if (t >= zoom_end_s_) return zoom_to_;
    const double a = (t - zoom_start_s_) / (zoom_end_s_ - zoom_start_s_);
    return zoom_from_ + static_cast<int>(std::lround(a * (zoom_to_ - zoom_from_)));
  }
  std::shared_ptr<Clock> clock_;
  PtzPosition pos_;
  double full_travel_s_ = 0, zoom_start_s_ = 0, zoom_end_s_ = 0;
  int zoom_from_ = 0, zoom_to_ = 0;
  std::uint64_t seq_ = 0;
};

class FakeVibrometer final : public Vibrometer {
 public:
  std::string name() const override { return "fake LDV"; }
  Result<FocusRange> focus_range() override { return FocusRange{0, 3300}; }
  Result<int> focus_step() override { return step_; }
  Status set_focus_step(int s) override {
    if (s < 0 || s > 3300) return {StatusCode::out_of_range, "fake LDV: focus beyond range"};
    step_ = s;
    return {};
  }
  Status start_autofocus(AutofocusSpan) override { return start_autofocus_area(0, 3300); }
  Status start_autofocus_area(int lo, int hi) override {
    polls_ = 0;
    state_ = AutofocusState::searching;
    area_ = {lo, hi};
    return {};
  }
  Result<AutofocusStatus> autofocus_status() override {
    if (state_ == AutofocusState::searching && ++polls_ >= 3) {
      state_ = AutofocusState::found;
      step_ = std::clamp(2581, area_.min_step, area_.max_step);
    }
    return AutofocusStatus{state_, state_ == AutofocusState::found ? 1.0 : 0.5};
  }
  Result<int> signal_level() override { return 512 - std::min(512, std::abs(step_ - 2581)); }
  Result<int> signal_level_full_scale() override { return 512; }
  Status set_laser(bool on) override {
    laser_ = on;
    return {};
  }
  Result<bool> laser_on() override { return laser_; }
  Status set_velocity_range(double r) override {
    range_ = r;
    return {};
  }
  Result<double> velocity_range() override { return range_; }
  std::uint64_t commands_sent() const override { return 0; }

 private:
  int step_ = 1000, polls_ = 0;
  FocusRange area_;
  AutofocusState state_ = AutofocusState::idle;
  bool laser_ = false;
  double range_ = 10.0;
};

}  // namespace ldv::drivers::testing
