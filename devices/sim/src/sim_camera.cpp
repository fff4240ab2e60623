// Simulated PTZ camera: frame clock, pan/tilt/zoom travel times, rendering through the World.
#include "ldv/sim/sim_camera.h"

#include <algorithm>
#include <cmath>

namespace ldv::sim {

SimPtzCamera::SimPtzCamera(std::shared_ptr<World> world, std::shared_ptr<Clock> clock,
                           std::uint64_t seed)
    : world_(std::move(world)),
      clock_(std::move(clock)),
      seed_(seed),
      params_(world_->scene().ptz),
      renderer_(std::make_unique<Renderer>(world_)) {
  view_ = world_->camera_view();
  last_view_ = view_;
}

SimPtzCamera::~SimPtzCamera() = default;

Result<CameraFrame> SimPtzCamera::grab(double timeout_s) {
  std::lock_guard lock(mutex_);
  const double period = params_.frame_period_s;
  const double now = clock_->now_s();
  // The next frame exposed after the call; frames sit on a fixed grid of device time.
  double k = std::floor(now / period + 1e-9) + 1.0;
  double t = k * period;
  if (t <= last_frame_time_s_ + 1e-12) t = last_frame_time_s_ + period;
  if (t - now > timeout_s) {
    clock_->sleep_for(timeout_s);
    return Status{StatusCode::timeout,
                  "camera: no frame within " + std::to_string(timeout_s) + " s"};
  }
  if (!clock_->sleep_until(t)) return Status{StatusCode::cancelled, "camera grab stopped"};
  update_zoom_locked(t);  // a frame exposed while the lens travels shows the zoom of that instant
  CameraView v = view_;
  v.time_s = t;
  RenderOptions o = options_;
  o.frame_index = static_cast<std::uint64_t>(std::llround(t / period)) ^ (seed_ << 20);
  CameraFrame f;
  f.image_bgr = renderer_->render(v, o);
  f.device_time_s = t;
  f.sequence = sequence_++;
  last_frame_time_s_ = t;
  last_view_ = v;
  return f;
}

Status SimPtzCamera::move_to(double pan_rad, double tilt_rad) {
  if (!std::isfinite(pan_rad) || !std::isfinite(tilt_rad))
    return {StatusCode::invalid_argument, "camera move_to: non-finite angles"};
  if (pan_rad < params_.pan_min_rad || pan_rad > params_.pan_max_rad ||
      tilt_rad < params_.tilt_min_rad || tilt_rad > params_.tilt_max_rad)
    return {StatusCode::out_of_range, "camera move_to: target outside the pan/tilt limits"};
  std::lock_guard lock(mutex_);
  clock_->sleep_for(params_.serial_round_trip_s);
  const double travel = std::max(std::abs(pan_rad - view_.pan_rad) / params_.pan_speed_rad_s,
                                 std::abs(tilt_rad - view_.tilt_rad) / params_.tilt_speed_rad_s);
  clock_->sleep_for(travel);
  update_zoom_locked(clock_->now_s());
  view_.pan_rad = pan_rad;
  view_.tilt_rad = tilt_rad;
  world_->set_camera_view(view_);
  return {};
}

Status SimPtzCamera::set_zoom(int zoom_position) {
  if (Status s = start_zoom(zoom_position); !s.ok()) return s;
  return await_zoom();
}

Status SimPtzCamera::start_zoom(int zoom_position) {
  if (zoom_position < 0 || zoom_position > params_.zoom_max)
    return {StatusCode::out_of_range, "camera zoom " + std::to_string(zoom_position) +
                                          " outside [0, " + std::to_string(params_.zoom_max) + "]"};
  std::lock_guard lock(mutex_);
  clock_->sleep_for(params_.serial_round_trip_s);
  const double now = clock_->now_s();
  update_zoom_locked(now);  // a zoom already in travel continues from where it is
  zoom_from_ = view_.zoom_position;
  zoom_to_ = zoom_position;
  zoom_start_s_ = now;
  zoom_end_s_ =
      now + params_.zoom_full_travel_s * std::abs(zoom_position - zoom_from_) / params_.zoom_max;
  return {};
}

Status SimPtzCamera::await_zoom(double timeout_s) {
  std::lock_guard lock(mutex_);
  const double now = clock_->now_s();
  if (zoom_end_s_ > now + timeout_s) {
    clock_->sleep_for(timeout_s);
    update_zoom_locked(clock_->now_s());
    return {StatusCode::timeout,
            "camera: zoom still travelling after " + std::to_string(timeout_s) + " s"};
  }
  clock_->sleep_until(zoom_end_s_);
  update_zoom_locked(clock_->now_s());
  return {};
}

void SimPtzCamera::update_zoom_locked(double now_s) {
  if (zoom_end_s_ < zoom_start_s_) return;  // nothing in travel
  int z = zoom_to_;
  if (now_s < zoom_end_s_) {
    const double a = (now_s - zoom_start_s_) / (zoom_end_s_ - zoom_start_s_);
    z = zoom_from_ + static_cast<int>(std::lround(a * (zoom_to_ - zoom_from_)));
  } else {
    zoom_end_s_ = zoom_start_s_ - 1.0;  // arrived
  }
  if (z == view_.zoom_position) return;
  view_.zoom_position = z;
  world_->set_camera_view(view_);
}

Result<PtzPosition> SimPtzCamera::position() {
  std::lock_guard lock(mutex_);
  clock_->sleep_for(2 * params_.serial_round_trip_s);  // pan/tilt inquiry and zoom inquiry
  update_zoom_locked(clock_->now_s());
  PtzPosition p;
  p.pan_rad = view_.pan_rad;
  p.tilt_rad = view_.tilt_rad;
  p.zoom_position = view_.zoom_position;
  return p;
}

Result<PtzLimits> SimPtzCamera::limits() {
  PtzLimits l;
  l.pan_min_rad = params_.pan_min_rad;
  l.pan_max_rad = params_.pan_max_rad;
  l.tilt_min_rad = params_.tilt_min_rad;
  l.tilt_max_rad = params_.tilt_max_rad;
  l.zoom_min = 0;
  l.zoom_max = params_.zoom_max;
  l.width_px = params_.width_px;
  l.height_px = params_.height_px;
  l.frame_period_s = params_.frame_period_s;
  return l;
}

CameraView SimPtzCamera::last_view() const {
  std::lock_guard lock(const_cast<std::mutex&>(mutex_));
  return last_view_;
}

const SpotRender& SimPtzCamera::last_spot() const {
  return renderer_->last_spot();
}

void SimPtzCamera::set_render_options(const RenderOptions& options) {
  std::lock_guard lock(mutex_);
  options_ = options;
}

}  // namespace ldv::sim
