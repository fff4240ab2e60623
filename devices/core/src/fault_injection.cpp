// Fault-injecting wrappers over the device interfaces (see fault_injection.h).
#include "ldv/devices/fault_injection.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace ldv {

const char* to_string(FaultDevice d) {
  switch (d) {
    case FaultDevice::camera: return "camera";
    case FaultDevice::ptu: return "ptu";
    case FaultDevice::ldv: return "ldv";
    case FaultDevice::velocity: return "velocity";
  }
  return "?";
}

const char* to_string(FaultKind k) {
  switch (k) {
    case FaultKind::timeout: return "timeout";
    case FaultKind::disconnect: return "disconnect";
    case FaultKind::stuck_motor: return "stuck_motor";
    case FaultKind::corrupt_frame: return "corrupt_frame";
    case FaultKind::missing_frame: return "missing_frame";
    case FaultKind::audio_gap: return "audio_gap";
  }
  return "?";
}

std::vector<FaultKind> fault_kinds_for(FaultDevice d) {
  switch (d) {
    case FaultDevice::camera:
      return {FaultKind::timeout, FaultKind::disconnect, FaultKind::corrupt_frame,
              FaultKind::missing_frame};
    case FaultDevice::ptu:
      return {FaultKind::timeout, FaultKind::disconnect, FaultKind::stuck_motor};
    case FaultDevice::ldv:
      return {FaultKind::timeout, FaultKind::disconnect, FaultKind::stuck_motor};
    case FaultDevice::velocity:
      return {FaultKind::timeout, FaultKind::disconnect, FaultKind::audio_gap};
  }
  return {};
}

std::vector<FaultEvent> random_fault_plan(std::uint64_t seed, double start_s, double end_s,
                                          double per_minute) {
  std::vector<FaultEvent> plan;
  if (!(per_minute > 0) || !(end_s > start_s)) return plan;
  std::mt19937_64 rng(seed);
  std::exponential_distribution<double> gap(per_minute / 60.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<std::pair<FaultDevice, FaultKind>> pairs = [] {
    std::vector<std::pair<FaultDevice, FaultKind>> p;
    for (FaultDevice d :
         {FaultDevice::camera, FaultDevice::ptu, FaultDevice::ldv, FaultDevice::velocity})
      for (FaultKind k : fault_kinds_for(d)) p.emplace_back(d, k);
    return p;
  }();
  for (double t = start_s + gap(rng); t < end_s; t += gap(rng)) {
    const auto& [d, k] = pairs[std::size_t(u(rng) * pairs.size()) % pairs.size()];
    FaultEvent e;
    e.start_s = t;
    e.device = d;
    e.kind = k;
    e.duration_s = k == FaultKind::disconnect ? 1.0 + 7.0 * u(rng) : 0.2 + 2.8 * u(rng);
    plan.push_back(e);
  }
  return plan;
}

FaultInjector::FaultInjector(std::shared_ptr<Clock> clock, std::vector<FaultEvent> plan)
    : clock_(std::move(clock)) {
  std::sort(plan.begin(), plan.end(),
            [](const FaultEvent& a, const FaultEvent& b) { return a.start_s < b.start_s; });
  for (const FaultEvent& e : plan) records_.push_back({e, 0, -1});
}

std::optional<FaultEvent> FaultInjector::active(FaultDevice device) {
  const double now = clock_->now_s();
  std::lock_guard lock(mutex_);
  for (FaultRecord& r : records_) {
    if (r.event.start_s > now) break;
    if (r.event.device == device && now < r.event.end_s()) {
      ++r.calls_affected;
      return r.event;
    }
  }
  return std::nullopt;
}

void FaultInjector::answered(FaultDevice device) {
  const double now = clock_->now_s();
  std::lock_guard lock(mutex_);
  for (FaultRecord& r : records_) {
    if (r.event.start_s > now) break;
    if (r.event.device == device && r.injected() && !r.recovered() && now >= r.event.end_s())
      r.recovered_s = now;
  }
}

void FaultInjector::add_lost_samples(std::uint64_t n) {
  std::lock_guard lock(mutex_);
  lost_samples_ += n;
}

std::uint64_t FaultInjector::lost_samples() const {
  std::lock_guard lock(mutex_);
  return lost_samples_;
}

std::vector<FaultRecord> FaultInjector::records() const {
  std::lock_guard lock(mutex_);
  return records_;
}

namespace {

// What a fault does to a call that has no special behaviour for it: a timeout waits `timeout_s`
// of device time first, a disconnect fails at once; other kinds pass the call through.
std::optional<Status> generic_failure(FaultInjector& inj, const FaultEvent& e, const char* what,
                                      double timeout_s) {
  if (e.kind == FaultKind::timeout) {
    inj.clock().sleep_for(timeout_s);
    return Status(StatusCode::timeout, std::string(what) + ": no answer (injected timeout)");
  }
  if (e.kind == FaultKind::disconnect)
    return Status(StatusCode::disconnected, std::string(what) + ": disconnected (injected)");
  return std::nullopt;
}

template <typename R>
R pass(FaultInjector& inj, FaultDevice dev, R r) {
  if (r.ok()) inj.answered(dev);
  return r;
}

class FaultyCamera final : public PtzCamera {
 public:
  FaultyCamera(std::shared_ptr<PtzCamera> inner, std::shared_ptr<FaultInjector> inj)
      : in_(std::move(inner)), inj_(std::move(inj)) {}
  std::string name() const override { return in_->name() + " (fault injection)"; }
  Result<CameraFrame> grab(double timeout_s) override {
    if (auto e = inj_->active(FaultDevice::camera)) {
      if (auto s = generic_failure(*inj_, *e, "camera grab", timeout_s)) return *s;
      if (e->kind == FaultKind::missing_frame) {
        auto skipped = in_->grab(timeout_s);  // exposed but never delivered
        if (!skipped) return skipped;
      } else if (e->kind == FaultKind::corrupt_frame) {
        auto f = in_->grab(timeout_s);
        if (!f) return f;
        if ((++corrupt_count_ & 1u) == 0)  // every other one fails its check at the driver
          return Status(StatusCode::protocol_error, "camera: frame failed its check (injected)");
        // The rest arrive with garbage: a band of rows of random bytes (a torn transfer).
        cv::Mat img = f->image_bgr.clone();
        const int rows = std::max(1, img.rows / 6);
        const int y0 = int((corrupt_count_ * 7919u) % unsigned(std::max(1, img.rows - rows)));
        cv::Mat band = img.rowRange(y0, y0 + rows);
        cv::randu(band, cv::Scalar::all(0), cv::Scalar::all(255));
        f->image_bgr = img;
        return f;
      }
    }
    return pass(*inj_, FaultDevice::camera, in_->grab(timeout_s));
  }
  Status move_to(double pan_rad, double tilt_rad) override {
    if (auto e = inj_->active(FaultDevice::camera))
      if (auto s = generic_failure(*inj_, *e, "camera move", 1.0)) return *s;
    return pass(*inj_, FaultDevice::camera, in_->move_to(pan_rad, tilt_rad));
  }
  Status set_zoom(int zoom) override {
    if (auto e = inj_->active(FaultDevice::camera))
      if (auto s = generic_failure(*inj_, *e, "camera zoom", 1.0)) return *s;
    return pass(*inj_, FaultDevice::camera, in_->set_zoom(zoom));
  }
  Status start_zoom(int zoom) override {
    if (auto e = inj_->active(FaultDevice::camera))
      if (auto s = generic_failure(*inj_, *e, "camera zoom", 1.0)) return *s;
    return pass(*inj_, FaultDevice::camera, in_->start_zoom(zoom));
  }
  Status await_zoom(double timeout_s) override {
    if (auto e = inj_->active(FaultDevice::camera))
      if (auto s = generic_failure(*inj_, *e, "camera zoom wait", timeout_s)) return *s;
    return pass(*inj_, FaultDevice::camera, in_->await_zoom(timeout_s));
  }
  Result<PtzPosition> position() override {
    if (auto e = inj_->active(FaultDevice::camera))
      if (auto s = generic_failure(*inj_, *e, "camera position", 0.5)) return *s;
    return pass(*inj_, FaultDevice::camera, in_->position());
  }
  Result<PtzLimits> limits() override {
    if (auto e = inj_->active(FaultDevice::camera))
      if (auto s = generic_failure(*inj_, *e, "camera limits", 0.5)) return *s;
    return pass(*inj_, FaultDevice::camera, in_->limits());
  }

 private:
  std::shared_ptr<PtzCamera> in_;
  std::shared_ptr<FaultInjector> inj_;
  unsigned corrupt_count_ = 0;
};

class FaultyPtu final : public PanTiltUnit {
 public:
  FaultyPtu(std::shared_ptr<PanTiltUnit> inner, std::shared_ptr<FaultInjector> inj)
      : in_(std::move(inner)), inj_(std::move(inj)) {}
  std::string name() const override { return in_->name() + " (fault injection)"; }
  Result<PtuLimits> limits() override {
    if (auto e = inj_->active(FaultDevice::ptu))
      if (auto s = generic_failure(*inj_, *e, "PTU limits", 0.5)) return *s;
    return pass(*inj_, FaultDevice::ptu, in_->limits());
  }
  Status move_to(double pan_rad, double tilt_rad) override {
    if (auto e = inj_->active(FaultDevice::ptu)) {
      if (auto s = generic_failure(*inj_, *e, "PTU move", 0.5)) return *s;
      if (e->kind == FaultKind::stuck_motor) return {};  // acknowledged, nothing moves
    }
    return pass(*inj_, FaultDevice::ptu, in_->move_to(pan_rad, tilt_rad));
  }
  Status move_by(double dp, double dt) override {
    if (auto e = inj_->active(FaultDevice::ptu)) {
      if (auto s = generic_failure(*inj_, *e, "PTU move", 0.5)) return *s;
      if (e->kind == FaultKind::stuck_motor) return {};
    }
    return pass(*inj_, FaultDevice::ptu, in_->move_by(dp, dt));
  }
  Status set_speed(double p, double t) override {
    if (auto e = inj_->active(FaultDevice::ptu))
      if (auto s = generic_failure(*inj_, *e, "PTU speed", 0.5)) return *s;
    return pass(*inj_, FaultDevice::ptu, in_->set_speed(p, t));
  }
  Status await_motion(double timeout_s) override {
    if (auto e = inj_->active(FaultDevice::ptu))
      if (auto s = generic_failure(*inj_, *e, "PTU await", std::min(timeout_s, 0.5))) return *s;
    return pass(*inj_, FaultDevice::ptu, in_->await_motion(timeout_s));
  }
  Status halt() override { return in_->halt(); }  // a halt always goes through (safety)
  Result<geom::PanTilt> position() override {
    if (auto e = inj_->active(FaultDevice::ptu))
      if (auto s = generic_failure(*inj_, *e, "PTU position", 0.5)) return *s;
    return pass(*inj_, FaultDevice::ptu, in_->position());
  }

 private:
  std::shared_ptr<PanTiltUnit> in_;
  std::shared_ptr<FaultInjector> inj_;
};

class FaultyLdv final : public Vibrometer {
 public:
  FaultyLdv(std::shared_ptr<Vibrometer> inner, std::shared_ptr<FaultInjector> inj)
      : in_(std::move(inner)), inj_(std::move(inj)) {}
  std::string name() const override { return in_->name() + " (fault injection)"; }
#define LDV_FAULTY_CALL(what, call)                                       \
  if (auto e = inj_->active(FaultDevice::ldv))                            \
    if (auto s = generic_failure(*inj_, *e, "LDV " what, 0.5)) return *s; \
  return pass(*inj_, FaultDevice::ldv, in_->call)
  Result<FocusRange> focus_range() override {
    LDV_FAULTY_CALL("focus range", focus_range());
  }
  Result<int> focus_step() override {
    LDV_FAULTY_CALL("focus step", focus_step());
  }
  Status set_focus_step(int step) override {
    if (auto e = inj_->active(FaultDevice::ldv)) {
      if (auto s = generic_failure(*inj_, *e, "LDV focus", 0.5)) return *s;
      if (e->kind == FaultKind::stuck_motor) return {};  // acknowledged, the motor stays
    }
    return pass(*inj_, FaultDevice::ldv, in_->set_focus_step(step));
  }
  Status start_autofocus(AutofocusSpan span) override {
    LDV_FAULTY_CALL("autofocus", start_autofocus(span));
  }
  Status start_autofocus_area(int a, int b) override {
    LDV_FAULTY_CALL("autofocus", start_autofocus_area(a, b));
  }
  Result<AutofocusStatus> autofocus_status() override {
    LDV_FAULTY_CALL("autofocus status", autofocus_status());
  }
  Result<int> signal_level() override {
    LDV_FAULTY_CALL("signal level", signal_level());
  }
  Result<int> signal_level_full_scale() override {
    LDV_FAULTY_CALL("full scale", signal_level_full_scale());
  }
  // Switching the laser off always goes through (safety); on is subject to faults.
  Status set_laser(bool on) override {
    if (on) {
      if (auto e = inj_->active(FaultDevice::ldv))
        if (auto s = generic_failure(*inj_, *e, "LDV laser", 0.5)) return *s;
    }
    return pass(*inj_, FaultDevice::ldv, in_->set_laser(on));
  }
  Result<bool> laser_on() override {
    LDV_FAULTY_CALL("laser state", laser_on());
  }
  Status set_velocity_range(double r) override {
    LDV_FAULTY_CALL("velocity range", set_velocity_range(r));
  }
  Result<double> velocity_range() override {
    LDV_FAULTY_CALL("velocity range", velocity_range());
  }
#undef LDV_FAULTY_CALL
  std::uint64_t commands_sent() const override {
    return in_->commands_sent();
  }

 private:
  std::shared_ptr<Vibrometer> in_;
  std::shared_ptr<FaultInjector> inj_;
};

class FaultyVelocity final : public VelocitySource {
 public:
  FaultyVelocity(std::shared_ptr<VelocitySource> inner, std::shared_ptr<FaultInjector> inj)
      : in_(std::move(inner)), inj_(std::move(inj)) {}
  double sample_rate_hz() const override { return in_->sample_rate_hz(); }
  Result<VelocityBlock> read(std::size_t frames, double timeout_s) override {
    if (auto e = inj_->active(FaultDevice::velocity)) {
      if (e->kind == FaultKind::timeout) {
        // The samples keep coming underneath; the ones of this wait are lost to the reader.
        auto b = in_->read(frames, timeout_s);
        if (b) inj_->add_lost_samples(b->volts.size());
        return Status(StatusCode::timeout, "velocity: no samples (injected timeout)");
      }
      if (e->kind == FaultKind::disconnect) {
        // Nothing arrives; the stream underneath runs on (the clock is moved by the others).
        return Status(StatusCode::disconnected, "velocity: sound card disconnected (injected)");
      }
      if (e->kind == FaultKind::audio_gap) {
        auto b = in_->read(frames, timeout_s);
        if (!b) return b;
        // Samples inside the fault window are lost (zeros), as a sound card overflow reports.
        std::size_t lost = 0;
        for (std::size_t i = 0; i < b->volts.size(); ++i) {
          const double t = b->start_time_s + double(i) / b->sample_rate_hz;
          if (t >= e->start_s && t < e->end_s()) {
            b->volts[i] = 0.0f;
            ++lost;
          }
        }
        b->dropped_samples += lost;
        inj_->add_lost_samples(lost);
        return b;
      }
    }
    return pass(*inj_, FaultDevice::velocity, in_->read(frames, timeout_s));
  }

 private:
  std::shared_ptr<VelocitySource> in_;
  std::shared_ptr<FaultInjector> inj_;
};

}  // namespace

DeviceSet with_faults(const DeviceSet& d, std::shared_ptr<FaultInjector> inj) {
  DeviceSet out;
  out.clock = d.clock;
  if (d.camera) out.camera = std::make_shared<FaultyCamera>(d.camera, inj);
  if (d.ptu) out.ptu = std::make_shared<FaultyPtu>(d.ptu, inj);
  if (d.ldv) out.ldv = std::make_shared<FaultyLdv>(d.ldv, inj);
  if (d.velocity) out.velocity = std::make_shared<FaultyVelocity>(d.velocity, inj);
  return out;
}

}  // namespace ldv
