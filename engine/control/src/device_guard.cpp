// Device calls reported, retried and recovered (see device_guard.h).
#include "ldv/control/device_guard.h"

#include <algorithm>
#include <cstdio>

namespace ldv::control {

bool is_transient(const Status& s) {
  switch (s.code()) {
    case StatusCode::timeout:
    case StatusCode::disconnected:
    case StatusCode::protocol_error:
    case StatusCode::busy:
    case StatusCode::device_error:
    case StatusCode::io_error: return true;
    default: return false;
  }
}

namespace {

const Status& status_of(const Status& s) {
  return s;
}
template <typename T>
const Status& status_of(const Result<T>& r) {
  static const Status ok;
  return r.ok() ? ok : r.status();
}

class Guard {
 public:
  Guard(std::shared_ptr<Clock> clock, DeviceGuardOptions o, DeviceFaultReport report,
        std::shared_ptr<DeviceGuardStats> stats, const char* device)
      : clock_(std::move(clock)),
        o_(o),
        report_(std::move(report)),
        stats_(std::move(stats)),
        device_(device) {}

  // Runs `call` up to `attempts` times while it fails transiently.
  template <typename F>
  auto run(const char* what, F&& call, int attempts = 0) -> decltype(call()) {
    if (attempts <= 0) attempts = o_.attempts;
    double backoff = o_.first_backoff_s;
    for (int k = 1;; ++k) {
      auto r = call();
      const Status& s = status_of(r);
      if (s.ok()) {
        if (k > 1) {
          if (stats_) ++stats_->recovered;
          say(std::string(what) + ": answers again after " + std::to_string(k - 1) +
              (k == 2 ? " retry" : " retries"));
        }
        return r;
      }
      if (!is_transient(s) || s.code() == StatusCode::cancelled) return r;
      if (stats_) ++stats_->failures;
      if (k >= attempts) {
        if (stats_) ++stats_->gave_up;
        say(std::string(what) + " failed " + std::to_string(k) + (k == 1 ? " time" : " times") +
            ", giving up for now: " + s.to_string());
        return r;
      }
      char b[64];
      std::snprintf(b, sizeof b, ", retrying in %.2f s", backoff);
      say(std::string(what) + " failed (" + s.to_string() + ")" + b);
      if (stats_) ++stats_->retries;
      if (clock_) clock_->sleep_for(backoff);
      backoff = std::min(o_.max_backoff_s, 2 * backoff);
    }
  }
  // Reported, never repeated.
  template <typename F>
  auto once(const char* what, F&& call) -> decltype(call()) {
    auto r = call();
    const Status& s = status_of(r);
    if (!s.ok() && is_transient(s)) {
      if (stats_) ++stats_->failures;
      say(std::string(what) + " failed (not repeated): " + s.to_string());
    }
    return r;
  }

 private:
  void say(const std::string& text) {
    if (report_) report_(device_, text);
  }
  std::shared_ptr<Clock> clock_;
  DeviceGuardOptions o_;
  DeviceFaultReport report_;
  std::shared_ptr<DeviceGuardStats> stats_;
  const char* device_;
};

class GuardedCamera final : public PtzCamera {
 public:
  GuardedCamera(std::shared_ptr<PtzCamera> in, Guard g) : in_(std::move(in)), g_(std::move(g)) {}
  std::string name() const override { return in_->name(); }
  Result<CameraFrame> grab(double timeout_s) override {
    return g_.run("grab", [&] { return in_->grab(timeout_s); });
  }
  Status move_to(double p, double t) override {
    return g_.run("move", [&] { return in_->move_to(p, t); });
  }
  Status set_zoom(int z) override {
    return g_.run("zoom", [&] { return in_->set_zoom(z); });
  }
  // Both repeat safely: the zoom is absolute, and waiting again only waits.
  Status start_zoom(int z) override {
    return g_.run("zoom", [&] { return in_->start_zoom(z); });
  }
  Status await_zoom(double timeout_s) override {
    return g_.run("zoom wait", [&] { return in_->await_zoom(timeout_s); });
  }
  Result<PtzPosition> position() override {
    return g_.run("position", [&] { return in_->position(); });
  }
  Result<PtzLimits> limits() override {
    return g_.run("limits", [&] { return in_->limits(); });
  }

 private:
  std::shared_ptr<PtzCamera> in_;
  Guard g_;
};

class GuardedPtu final : public PanTiltUnit {
 public:
  GuardedPtu(std::shared_ptr<PanTiltUnit> in, Guard g) : in_(std::move(in)), g_(std::move(g)) {}
  std::string name() const override { return in_->name(); }
  Result<PtuLimits> limits() override {
    return g_.run("limits", [&] { return in_->limits(); });
  }
  // Absolute moves repeat safely; relative ones would add up.
  Status move_to(double p, double t) override {
    return g_.run("move", [&] { return in_->move_to(p, t); });
  }
  Status move_by(double dp, double dt) override {
    return g_.once("relative move", [&] { return in_->move_by(dp, dt); });
  }
  Status set_speed(double p, double t) override {
    return g_.run("speed", [&] { return in_->set_speed(p, t); });
  }
  Status await_motion(double timeout_s) override {
    return g_.run("await motion", [&] { return in_->await_motion(timeout_s); });
  }
  Status halt() override {
    return g_.run(
        "halt", [&] { return in_->halt(); }, 10);
  }
  Result<geom::PanTilt> position() override {
    return g_.run("position", [&] { return in_->position(); });
  }

 private:
  std::shared_ptr<PanTiltUnit> in_;
  Guard g_;
};

class GuardedLdv final : public Vibrometer {
 public:
  GuardedLdv(std::shared_ptr<Vibrometer> in, Guard g) : in_(std::move(in)), g_(std::move(g)) {}
  std::string name() const override { return in_->name(); }
  Result<FocusRange> focus_range() override {
    return g_.run("focus range", [&] { return in_->focus_range(); });
  }
  Result<int> focus_step() override {
    return g_.run("focus step", [&] { return in_->focus_step(); });
  }
  Status set_focus_step(int s) override {
    return g_.run("set focus", [&] { return in_->set_focus_step(s); });
  }
  Status start_autofocus(AutofocusSpan span) override {
    return g_.run("autofocus", [&] { return in_->start_autofocus(span); });
  }
  Status start_autofocus_area(int a, int b) override {
    return g_.run("autofocus", [&] { return in_->start_autofocus_area(a, b); });
  }
  Result<AutofocusStatus> autofocus_status() override {
    return g_.run("autofocus status", [&] { return in_->autofocus_status(); });
  }
  Result<int> signal_level() override {
    return g_.run("signal level", [&] { return in_->signal_level(); });
  }
  Result<int> signal_level_full_scale() override {
    return g_.run("full scale", [&] { return in_->signal_level_full_scale(); });
  }
  Status set_laser(bool on) override {
    return g_.run(
        on ? "laser on" : "laser off", [&] { return in_->set_laser(on); }, on ? 0 : 10);
  }
  Result<bool> laser_on() override {
    return g_.run("laser state", [&] { return in_->laser_on(); });
  }
  Status set_velocity_range(double r) override {
    return g_.run("velocity range", [&] { return in_->set_velocity_range(r); });
  }
  Result<double> velocity_range() override {
    return g_.run("velocity range", [&] { return in_->velocity_range(); });
  }
  std::uint64_t commands_sent() const override { return in_->commands_sent(); }

 private:
  std::shared_ptr<Vibrometer> in_;
  Guard g_;
};

class GuardedVelocity final : public VelocitySource {
 public:
  GuardedVelocity(std::shared_ptr<VelocitySource> in, Guard g)
      : in_(std::move(in)), g_(std::move(g)) {}
  double sample_rate_hz() const override { return in_->sample_rate_hz(); }
  Result<VelocityBlock> read(std::size_t frames, double timeout_s) override {
    return g_.run("read", [&] { return in_->read(frames, timeout_s); });
  }

 private:
  std::shared_ptr<VelocitySource> in_;
  Guard g_;
};

}  // namespace

DeviceSet guard_devices(const DeviceSet& d, DeviceGuardOptions o, DeviceFaultReport report,
                        std::shared_ptr<DeviceGuardStats> stats) {
  DeviceSet out;
  out.clock = d.clock;
  auto guard = [&](const char* name) { return Guard(d.clock, o, report, stats, name); };
  if (d.camera) out.camera = std::make_shared<GuardedCamera>(d.camera, guard("camera"));
  if (d.ptu) out.ptu = std::make_shared<GuardedPtu>(d.ptu, guard("ptu"));
  if (d.ldv) out.ldv = std::make_shared<GuardedLdv>(d.ldv, guard("ldv"));
  if (d.velocity) out.velocity = std::make_shared<GuardedVelocity>(d.velocity, guard("velocity"));
  return out;
}

}  // namespace ldv::control
