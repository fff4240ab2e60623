// Simulated PTU-D46: device-time costs, quantisation, limits, trapezoidal slews.
#include "ldv/sim/sim_ptu.h"

#include <cmath>
#include <sstream>

namespace ldv::sim {

namespace {

std::string deg(double rad) {
  std::ostringstream s;
  s.precision(6);
  s << geom::rad_to_deg(rad) << " deg";
  return s.str();
}

}  // namespace

SimPanTiltUnit::SimPanTiltUnit(std::shared_ptr<World> world, std::shared_ptr<Clock> clock)
    : world_(std::move(world)), clock_(std::move(clock)), params_(world_->scene().ptu) {
  pan_speed_rad_s_ = tilt_speed_rad_s_ = params_.default_speed_rad_s;
  const PtuMotion m = world_->ptu_motion();
  commanded_ = {quantise(m.to.pan_rad), quantise(m.to.tilt_rad)};
}

double SimPanTiltUnit::quantise(double angle_rad) const {
  return std::round(angle_rad / params_.resolution_rad) * params_.resolution_rad;
}

Result<PtuLimits> SimPanTiltUnit::limits() {
  clock_->sleep_for(params_.serial_round_trip_s);
  PtuLimits l;
  l.pan_min_rad = params_.pan_min_rad;
  l.pan_max_rad = params_.pan_max_rad;
  l.tilt_min_rad = params_.tilt_min_rad;
  l.tilt_max_rad = params_.tilt_max_rad;
  l.pan_resolution_rad = params_.resolution_rad;
  l.tilt_resolution_rad = params_.resolution_rad;
  l.max_speed_rad_s = params_.max_speed_rad_s;
  return l;
}

Status SimPanTiltUnit::move_to(double pan_rad, double tilt_rad) {
  if (!std::isfinite(pan_rad) || !std::isfinite(tilt_rad))
    return {StatusCode::invalid_argument, "PTU move_to: non-finite target"};
  const double pan_q = quantise(pan_rad), tilt_q = quantise(tilt_rad);
  const double eps = 0.5 * params_.resolution_rad;
  if (pan_q < params_.pan_min_rad - eps || pan_q > params_.pan_max_rad + eps)
    return {StatusCode::out_of_range, "PTU pan target " + deg(pan_rad) + " outside [" +
                                          deg(params_.pan_min_rad) + ", " +
                                          deg(params_.pan_max_rad) + "]"};
  if (tilt_q < params_.tilt_min_rad - eps || tilt_q > params_.tilt_max_rad + eps)
    return {StatusCode::out_of_range, "PTU tilt target " + deg(tilt_rad) + " outside [" +
                                          deg(params_.tilt_min_rad) + ", " +
                                          deg(params_.tilt_max_rad) + "]"};
  std::lock_guard lock(mutex_);
  // The command travels to the unit; the slew starts when it has been received.
  clock_->sleep_for(params_.serial_round_trip_s);
  const double now = clock_->now_s();
  PtuMotion m;
  m.start_time_s = now;
  m.from = world_->ptu_motion().at(now);
  m.to = {pan_q, tilt_q};
  m.pan_speed_rad_s = pan_speed_rad_s_;
  m.tilt_speed_rad_s = tilt_speed_rad_s_;
  m.accel_rad_s2 = params_.accel_rad_s2;
  m.settle_s = params_.settle_s;
  world_->set_ptu_motion(m);
  commanded_ = m.to;
  return {};
}

Status SimPanTiltUnit::move_by(double delta_pan_rad, double delta_tilt_rad) {
  geom::PanTilt c;
  {
    std::lock_guard lock(mutex_);
    c = commanded_;
  }
  return move_to(c.pan_rad + delta_pan_rad, c.tilt_rad + delta_tilt_rad);
}

Status SimPanTiltUnit::set_speed(double pan_rad_s, double tilt_rad_s) {
  if (!std::isfinite(pan_rad_s) || !std::isfinite(tilt_rad_s) || pan_rad_s <= 0 || tilt_rad_s <= 0)
    return {StatusCode::invalid_argument, "PTU set_speed: speeds must be finite and > 0"};
  if (pan_rad_s > params_.max_speed_rad_s * (1 + 1e-9) ||
      tilt_rad_s > params_.max_speed_rad_s * (1 + 1e-9))
    return {StatusCode::out_of_range,
            "PTU speed above the maximum " + deg(params_.max_speed_rad_s) + "/s"};
  std::lock_guard lock(mutex_);
  clock_->sleep_for(2 * params_.serial_round_trip_s);  // PS and TS
  pan_speed_rad_s_ = pan_rad_s;
  tilt_speed_rad_s_ = tilt_rad_s;
  return {};
}

Status SimPanTiltUnit::await_motion(double timeout_s) {
  clock_->sleep_for(params_.serial_round_trip_s);
  const double deadline = clock_->now_s() + timeout_s;
  const double settled = world_->ptu_motion().settled_time_s();
  if (settled > deadline) {
    clock_->sleep_until(deadline);
    return {StatusCode::timeout, "PTU still moving after " + std::to_string(timeout_s) + " s"};
  }
  clock_->sleep_until(settled);
  return {};
}

Status SimPanTiltUnit::halt() {
  std::lock_guard lock(mutex_);
  clock_->sleep_for(params_.serial_round_trip_s);
  const double now = clock_->now_s();
  PtuMotion m = world_->ptu_motion();
  const geom::PanTilt here = m.at(now);
  m = PtuMotion{};
  m.start_time_s = now;
  m.from = here;
  m.to = here;
  world_->set_ptu_motion(m);
  commanded_ = {quantise(here.pan_rad), quantise(here.tilt_rad)};
  return {};
}

Result<geom::PanTilt> SimPanTiltUnit::position() {
  clock_->sleep_for(params_.serial_round_trip_s);
  const geom::PanTilt p = world_->ptu_motion().at(clock_->now_s());
  return geom::PanTilt{quantise(p.pan_rad), quantise(p.tilt_rad)};
}

}  // namespace ldv::sim
