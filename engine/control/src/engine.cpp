#include "ldv/control/engine.h"

#include <cmath>

#include "ldv/control/engine_wizard.h"
#include "ldv/control/mission.h"

#if __has_include("ldv/vision/spot.h")
#include <opencv2/imgproc.hpp>

#include "ldv/vision/spot.h"
#define LDV_CONTROL_HAS_VISION 1
#endif

namespace ldv::control {

// ---------------------------------------------------------------------------------------------
DevicePlant::DevicePlant(const DeviceSet& devices, const SafetyInterlock& interlock,
                         double ptu_speed_rad_s, std::optional<geom::FocusLaw> focus_law)
    : devices_(devices), interlock_(interlock), speed_(ptu_speed_rad_s), focus_law_(focus_law) {
  if (devices_.ptu) {
    if (auto lim = devices_.ptu->limits(); lim)
      resolution_ = {lim->pan_resolution_rad, lim->tilt_resolution_rad};
  }
}

Status DevicePlant::move_ptu(geom::PanTilt target, std::stop_token stop) {
  return move_ptu(target, stop, {});
}

Status DevicePlant::move_ptu(geom::PanTilt target, std::stop_token stop,
                             const WhileMoving& while_moving) {
  if (!devices_.ptu) return {StatusCode::disconnected, "no PTU"};
  const WhileMoving both = [&] {
    apply_pending_focus();
    if (while_moving) while_moving();
  };
  if (devices_.ldv)
    return move_ptu_blanking(*devices_.ptu, *devices_.ldv, interlock_, target, speed_, stop, both,
                             &speeds_);
  return move_ptu_safely(*devices_.ptu, interlock_, target, speed_, stop, both, &speeds_);
}

void DevicePlant::expect_spot_at_range(double range_m) {
  if (!focus_law_ || !devices_.ldv || !(range_m > 0)) return;
  pending_focus_step_ = static_cast<int>(std::lround(focus_law_->step_for_distance(range_m)));
}

void DevicePlant::apply_pending_focus() {
  if (!pending_focus_step_ || !devices_.ldv) return;
  const int step = *pending_focus_step_;
  pending_focus_step_.reset();
  // Near best focus the spot barely changes size: leave the motor alone within 20 steps.
  if (auto now = devices_.ldv->focus_step(); now && std::abs(*now - step) <= 20) return;
  (void)devices_.ldv->set_focus_step(step);  // best effort: a failed command only blurs the spot
}

Result<geom::PanTilt> DevicePlant::ptu_position() {
  if (!devices_.ptu) return Status(StatusCode::disconnected, "no PTU");
  return devices_.ptu->position();
}

Result<Eigen::Vector2d> DevicePlant::find_spot(const geom::EpipolarSegment& search,
                                               std::stop_token stop) {
  bool lit = false;
  Result<Eigen::Vector2d> spot = search_spot(search, stop, lit);
  if (!devices_.ldv || lit == lit_after_search_) return spot;
  // A failed command here fails the search too: the beam's state is then unknown.
  if (Status s = devices_.ldv->set_laser(lit_after_search_); !s.ok() && spot) return s;
  return spot;
}

Result<Eigen::Vector2d> DevicePlant::search_spot(const geom::EpipolarSegment& search,
                                                 std::stop_token stop, bool& lit) {
#ifdef LDV_CONTROL_HAS_VISION
  if (!devices_.camera || !devices_.ldv) return Status(StatusCode::disconnected, "no camera/LDV");
  if (stop.stop_requested()) return Status(StatusCode::cancelled, "cancelled");
  apply_pending_focus();
  // `lit` follows the commands sent (a failed one leaves it unknown: taken as lit, so that the
  // caller's final command is sent).
  const auto laser = [&](bool on) {
    lit = true;
    Status s = devices_.ldv->set_laser(on);
    if (s.ok()) lit = on;
    return s;
  };
  // Laser off, laser on, laser off again, one frame each: the laser is in the middle frame
  // only, while a person walking through the band changes between the two laser-off frames too
  // (vision::detect_spot_difference3). One frame period more than an off/on pair.
  // Each laser-off frame goes to the caller's check (the mission's beam watch): the one before
  // the first laser-on frame is a look at the new pose before it is lit, and a long search
  // alternates for a second and more, in which people walk.
  const auto clear_in = [&](const Result<CameraFrame>& frame) -> Status {
    if (!dark_frame_check_ || !frame || dark_frame_check_(frame->image_bgr)) return {};
    return {StatusCode::out_of_range, "beam watch: somebody is at the beam; spot search stopped"};
  };
  if (Status s = laser(false); !s.ok()) return s;
  auto off = devices_.camera->grab();
  if (Status s = clear_in(off); !s.ok()) return s;
  if (Status s = laser(true); !s.ok()) return s;
  if (!off) return off.status();
  auto on = devices_.camera->grab();
  if (Status s = laser(false); !s.ok()) return s;
  auto off_after = devices_.camera->grab();
  if (Status s = clear_in(off_after); !s.ok()) return s;
  if (!on) return on.status();
  if (!off_after) return off_after.status();
  last_on_ = on->image_bgr;
  vision::SpotSearchRegion region;
  region.epipolar = search.pixels;
  region.epipolar_half_width_px = 6.0;
  auto det =
      vision::detect_spot_difference3(off->image_bgr, on->image_bgr, off_after->image_bgr, region);
  if (!det) {
    // Calibration error can put the spot outside the band: look at the whole image once.
    det = vision::detect_spot_difference3(off->image_bgr, on->image_bgr, off_after->image_bgr, {});
  }
  if (!det && single_flash_ && single_flash_())
    return Status(StatusCode::device_error, "no laser spot found in a single flash");
  if (!det) {
    // A far spot at a short zoom holds only a few tens of grey levels x pixels, near the
    // noise: four more laser on/off pairs continue the alternation (off, on, off, on, ..., off:
    // five laser-on frames, each between two laser-off ones), the laser-off frames before and
    // after the laser-on ones are averaged apart (noise / 2 in each) and the band is searched
    // again, with the absolute peak floor lowered in proportion (it guards against
    // one-grey-level changes of single frames, which the average smooths the same way).
    // Pointing (issue #5): a focused spot on the lab's 172 m building at f = 2500 px peaks near
    // 20 grey levels (~3.4 after the detector's smoothing, against its 6 / sqrt(5) = 2.7 floor
    // with five laser-on frames), so half of such looks missed it: when the five-frame average
    // finds nothing, the alternation runs on to seventeen laser-on frames (floor 1.5, noise
    // halved again) and the band is searched once more. Only a look that finds no spot pays
    // the 0.8 s of the extra 24 frames.
    constexpr int kPairs = 4;
    constexpr int kMorePairs = 12;
    cv::Mat sum_on, sum_before, sum_after;
    on->image_bgr.convertTo(sum_on, CV_32FC3);
    off->image_bgr.convertTo(sum_before, CV_32FC3);
    off_after->image_bgr.convertTo(sum_after, CV_32FC3);
    cv::Mat last_off = off_after->image_bgr;
    // One more laser on/off pair of the alternation, added to the sums (it starts after a
    // laser-off frame). A laser command's failure is returned; `grabbed` is false when either
    // frame could not be grabbed (nothing added).
    bool grabbed = false;
    const auto accumulate_pair = [&]() -> Status {
      grabbed = false;
      if (Status s = laser(true); !s.ok()) return s;
      auto on_i = devices_.camera->grab();
      if (Status s = laser(false); !s.ok()) return s;
      auto off_i = devices_.camera->grab();
      if (Status s = clear_in(off_i); !s.ok()) return s;
      if (!off_i || !on_i) return {};
      cv::accumulate(on_i->image_bgr, sum_on);
      cv::accumulate(last_off, sum_before);
      cv::accumulate(off_i->image_bgr, sum_after);
      last_off = off_i->image_bgr;
      grabbed = true;
      return {};
    };
    int n_on = 1;
    for (int i = 0; i < kPairs; ++i) {
      if (stop.stop_requested()) return Status(StatusCode::cancelled, "cancelled");
      if (Status s = accumulate_pair(); !s.ok()) return s;
      if (!grabbed) break;
      ++n_on;
    }
    const auto averaged_look = [&] {
      const double n = n_on;
      cv::Mat mean_on, mean_before, mean_after;
      sum_on.convertTo(mean_on, CV_8UC3, 1.0 / n);
      sum_before.convertTo(mean_before, CV_8UC3, 1.0 / n);
      sum_after.convertTo(mean_after, CV_8UC3, 1.0 / n);
      vision::DifferenceSpotParams p;
      p.min_peak /= std::sqrt(n);
      return vision::detect_spot_difference3(mean_before, mean_on, mean_after, region, p);
    };
    det = averaged_look();
    for (int i = 0; !det && n_on == 1 + kPairs && i < kMorePairs; ++i) {
      if (stop.stop_requested()) return Status(StatusCode::cancelled, "cancelled");
      if (Status s = accumulate_pair(); !s.ok()) return s;
      if (!grabbed) break;
      if (i + 1 == kMorePairs) {
        n_on += kMorePairs;
        det = averaged_look();
      }
    }
  }
  if (!det) return Status(StatusCode::device_error, "no laser spot found");
  return det->pixel;
#else
  (void)search;
  (void)stop;
  lit = lit_after_search_;  // nothing was sent: nothing to restore
  return Status(StatusCode::not_supported, "built without ldv_vision: no spot detector");
#endif
}

// ---------------------------------------------------------------------------------------------
Engine::Engine(DeviceSet devices, geom::RigCalibration calibration, EngineOptions options)
    : devices_(std::move(devices)),
      calib_(std::move(calibration)),
      o_(options),
      interlock_(calib_.extrinsics, o_.interlock),
      plant_(devices_, interlock_, o_.ptu_speed_rad_s, calib_.focus) {
  state_.mission_phase = "idle";
  audio_ = std::make_unique<EngineAudio>(
      devices_, o_.audio_sink, [this](const std::string& l, const std::string& t) { log(l, t); },
      o_.audio);
  audio_->refresh(state_.audio, state_.devices, 0.0);
  snapshot_.store(std::make_shared<const Snapshot>(state_));
  log("info", "engine ready; calibration: " + calib_.source);
}

Engine::~Engine() {
  stop();
}

void Engine::start() {
  if (thread_.joinable()) return;
  thread_ = std::jthread([this](std::stop_token st) { run(st); });
}

void Engine::stop() {
  if (!thread_.joinable()) return;
  thread_.request_stop();
  {
    std::lock_guard lock(action_mutex_);
    action_stop_.request_stop();
  }
  queue_cv_.notify_all();
  thread_.join();
  audio_->stop_recording(state_.audio, "closed: engine stopped");  // final WAV headers
}

void Engine::push(Command command) {
  const auto* automatic = std::get_if<SetAutomatic>(&command);
  if (std::holds_alternative<CancelCurrent>(command) || (automatic && !automatic->on)) {
    std::lock_guard lock(action_mutex_);
    action_stop_.request_stop();
  }
  {
    std::lock_guard lock(queue_mutex_);
    queue_.push_back(std::move(command));
  }
  queue_cv_.notify_one();
}

namespace {
constexpr double kPollS = 0.25;
}  // namespace

void Engine::run(std::stop_token stop) {
  while (!stop.stop_requested()) {
    std::optional<Command> cmd;
    {
      std::unique_lock lock(queue_mutex_);
      if (queue_.empty() && !audio_->idle_listening()) {  // listening: the audio_ read paces
        // Idle: wait a tick (real time; device time advances by the devices' own calls).
        queue_cv_.wait_for(lock, stop, std::chrono::duration<double>(o_.tick_period_s),
                           [&] { return !queue_.empty(); });
      }
      if (!queue_.empty()) {
        cmd = std::move(queue_.front());
        queue_.pop_front();
      }
    }
    if (stop.stop_requested()) break;
    if (cmd) {
      std::stop_token action;
      {
        std::lock_guard lock(action_mutex_);
        action_stop_ = std::stop_source();
        action = action_stop_.get_token();
      }
      execute(*cmd, action);
      last_poll_s_.reset();  // show the command's effect in the next snapshot
    } else if (audio_->idle_listening()) {
      audio_->idle_tick(state_.audio, state_.devices);
    }
    publish(true);
  }
}

void Engine::log(const std::string& level, const std::string& text) {
  state_.log.push_back({devices_.clock ? devices_.clock->now_s() : 0.0, level, text});
  if (state_.log.size() > o_.max_log_lines) state_.log.erase(state_.log.begin());
}

CameraPose Engine::camera_pose() {
  CameraPose cam;
  int zoom = 0;
  if (devices_.camera) {
    if (auto p = devices_.camera->position(); p) {
      cam.pan_rad = p->pan_rad;
      cam.tilt_rad = p->tilt_rad;
      zoom = p->zoom_position;
    }
  }
  if (!calib_.intrinsics.empty()) cam.intrinsics = calib_.intrinsics.at(zoom);
  return cam;
}

void Engine::publish(bool grab_frame) {
  ++tick_;
  state_.tick = tick_;
  if (const auto now = std::chrono::steady_clock::now();
      now - rate_since_ >= std::chrono::seconds(1)) {
    state_.engine_ticks_per_s =
        double(tick_ - rate_since_tick_) / std::chrono::duration<double>(now - rate_since_).count();
    rate_since_ = now;
    rate_since_tick_ = tick_;
  }
  if (devices_.clock) state_.device_time_s = devices_.clock->now_s();
  audio_->refresh(state_.audio, state_.devices, state_.device_time_s);
  DeviceStates& d = state_.devices;
  // Polling the device states is seven device calls (about 0.1 s of serial round trips in
  // device time, real time on a real-time clock). Polling on every publish held the snapshot
  // rate near 1-5 per second and slowed the mission (which publishes on every frame and phase),
  // so the states are re-read at most every kPollS of device time, and right after a command;
  // snapshots in between carry the last ones.
  const double now_s = state_.device_time_s;
  const bool poll = !last_poll_s_ || !(now_s - *last_poll_s_ < kPollS && now_s >= *last_poll_s_);
  if (poll) last_poll_s_ = now_s;
  if (!poll && !grab_frame) {
    snapshot_.store(std::make_shared<const Snapshot>(state_));
    return;
  }
  if (devices_.camera) {
    if (grab_frame) {
      if (auto f = devices_.camera->grab(); f) {
        state_.frame_bgr = f->image_bgr;
        state_.frame_sequence = f->sequence;
        d.camera_status = "ok";
      } else {
        d.camera_status = f.status().to_string();
      }
    }
    if (poll) {
      if (auto p = devices_.camera->position(); p) {
        d.ptz_pan_rad = p->pan_rad;
        d.ptz_tilt_rad = p->tilt_rad;
        d.ptz_zoom_position = p->zoom_position;
      }
    }
  }
  if (poll && devices_.ptu) {
    if (auto p = devices_.ptu->position(); p) {
      d.ptu_pan_rad = p->pan_rad;
      d.ptu_tilt_rad = p->tilt_rad;
      d.ptu_status = "ok";
    } else {
      d.ptu_status = p.status().to_string();
    }
    if (auto l = devices_.ptu->limits(); l) {
      d.ptu_pan_min_rad = l->pan_min_rad;
      d.ptu_pan_max_rad = l->pan_max_rad;
      d.ptu_tilt_min_rad = l->tilt_min_rad;
      d.ptu_tilt_max_rad = l->tilt_max_rad;
    }
  }
  if (poll && devices_.ldv) {
    if (auto s = devices_.ldv->focus_step(); s) d.focus_step = *s;
    if (auto l = devices_.ldv->signal_level(); l) {
      d.signal_level = *l;
      d.ldv_status = "ok";
    } else {
      d.ldv_status = l.status().to_string();
    }
    if (auto on = devices_.ldv->laser_on(); on) d.laser_on = *on;
  }
  state_.no_go_zones.clear();
  for (const auto& z : interlock_.no_go_zones()) state_.no_go_zones.push_back(z.rect_px);
  if (last_spot_) {
    state_.distance_m = last_spot_->distance_m;
    const double b = baseline_m(calib_.extrinsics, {d.ptu_pan_rad, d.ptu_tilt_rad});
    state_.distance_error_m =
        calib_.depth_error(d.ptz_zoom_position, b).absolute_error_m(last_spot_->distance_m);
  }
  snapshot_.store(std::make_shared<const Snapshot>(state_));
}

void Engine::do_move_ptu(geom::PanTilt target, std::stop_token stop) {
  const Status s = plant_.move_ptu(target, stop);
  if (!s.ok())
    log(s.code() == StatusCode::out_of_range ? "warn" : "error", "PTU: " + s.to_string());
}

void Engine::do_focus(FocusStrategy strategy, std::stop_token stop) {
  if (!devices_.ldv || !devices_.clock) return log("error", "focus: no LDV");
  state_.mission_phase = "focusing";
  auto focuser = make_focuser(strategy);
  FocusRequest req;
  req.law = calib_.focus;
  req.memory = &focus_memory_;
  if (last_spot_) {
    req.distance_m = last_spot_->distance_m;
    req.distance_error_m = state_.distance_error_m.value_or(0.0);
  }
  const FocusOutcome out = focuser->focus(*devices_.ldv, *devices_.clock, req, stop);
  state_.focus_curve.clear();
  for (const auto& s : out.samples) state_.focus_curve.push_back(s);
  if (out.status.ok() && req.distance_m && out.predicted_step >= 0)
    focus_memory_.add(*req.distance_m, out.step - req.law.step_for_distance(*req.distance_m));
  log(out.status.ok() ? "info" : "warn",
      std::string("focus (") + to_string(strategy) + "): step " + std::to_string(out.step) +
          " level " + std::to_string(out.level) + " in " + std::to_string(out.device_time_s) +
          " s, " + std::to_string(out.commands) + " commands; " + out.path +
          (out.status.ok() ? "" : " - " + out.status.to_string()));
  state_.mission_phase = "idle";
}

void Engine::do_pick(const PickSurface& pick, std::stop_token stop) {
  if (!devices_.clock) return;
  state_.mission_phase = "pointing";
  PointingRequest req;
  req.camera = camera_pose();
  req.destination_px = {pick.x_px, pick.y_px};
  req.near_m = o_.scene_near_m;
  req.far_m = o_.scene_far_m;
  if (last_spot_)
    req.range_guess_m = (last_spot_->point_in_ldv - calib_.extrinsics.camera_t_in_ldv_m).norm();
  const PointingOutcome out = o_.pointing == PointingMethod::model
                                  ? point_model(plant_, calib_, *devices_.clock, req, {}, stop)
                                  : point_paper(plant_, calib_, *devices_.clock, req, {}, stop);
  if (out.spot) last_spot_ = out.spot;
  if (out.spot_px) state_.detected_spot = Pixel{out.spot_px->x(), out.spot_px->y()};
  log(out.converged ? "info" : "warn",
      "pointing: " + std::to_string(out.iterations) + " iterations, error " +
          std::to_string(out.final_error_px) + " px, " + std::to_string(out.device_time_s) +
          " s; " + out.note + (out.status.ok() ? "" : " - " + out.status.to_string()));
  if (!out.converged) {
    state_.mission_phase = "idle";
    return;
  }
  do_focus(o_.focus, stop);
  state_.mission_phase = "listening";
  audio_->begin_idle_listening();  // idle ticks read the velocity source until the next action
}

// Automatic mode: the mission runs on the engine thread until cancelled (CancelCurrent or
// SetAutomatic{false} stop it at once), publishing a snapshot for every frame it grabs.
void Engine::do_mission(std::stop_token stop) {
  MissionOptions mo;
  mo.focus = o_.focus;
  mo.pointing = o_.pointing;
  mo.near_m = o_.scene_near_m;
  mo.far_m = o_.scene_far_m;
  mo.duration_s = 1e9;
  MissionHooks hooks;
  hooks.on_phase = [&](const std::string& phase) {
    state_.mission_phase = phase;
    publish(false);
  };
  hooks.on_frame = [&](const cv::Mat& frame) {
    state_.frame_bgr = frame;
    ++state_.frame_sequence;  // a new frame: the UI uploads its texture on a sequence change
    publish(false);
  };
  hooks.on_log = [&](const std::string& level, const std::string& text) { log(level, text); };
  hooks.on_velocity = [&](const VelocityBlock& b) {  // live audio_ while listening
    audio_->on_block(b, state_.audio, state_.devices);
  };
  // Overlays: published with the next frame's snapshot.
  hooks.on_tracks = [&](const std::vector<Track>& tracks) { state_.tracks = tracks; };
  hooks.on_regions = [&](const std::vector<Region>& regions) { state_.regions = regions; };
  hooks.on_spot = [&](const Eigen::Vector2d& px) { state_.detected_spot = Pixel{px.x(), px.y()}; };
  hooks.on_selection = [&](const MissionSelection& sel) {
    state_.candidates.clear();
    for (std::size_t i = 0; i < sel.candidates.size(); ++i) {
      const MissionCandidate& m = sel.candidates[i];
      Candidate c;
      c.label = m.label;
      c.aim = Pixel{m.aim_px.x(), m.aim_px.y()};
      c.distance_m = m.distance_m;
      c.distance_error_m = m.distance_error_m;
      c.focus_step = m.focus_step;
      if (m.focus_step) c.level = static_cast<int>(std::lround(m.mean_level));
      c.score = m.rank_score;
      c.measured = m.focus_step.has_value() || !m.note.empty();
      c.chosen = int(i) == sel.chosen;
      state_.candidates.push_back(c);
    }
    if (sel.chosen >= 0) {
      const MissionCandidate& m = sel.candidates[std::size_t(sel.chosen)];
      state_.distance_m = m.distance_m;
      state_.distance_error_m = m.distance_error_m;
    }
    publish(false);
  };
  const MissionReport r = run_mission(devices_, calib_, mo, hooks, stop);
  state_.automatic = false;
  state_.mission_phase = "idle";
  log(r.status.ok() || r.status.code() == StatusCode::cancelled ? "info" : "warn",
      "automatic mode ended: " + r.status.to_string());
}

void Engine::do_seed(const SeedLaserSpot& seed, std::stop_token stop) {
  (void)seed;
  auto pos = plant_.ptu_position();
  if (!pos) return log("error", "PTU: " + pos.status().to_string());
  const CameraPose cam = camera_pose();
  const auto seg =
      geom::epipolar_segment(calib_.extrinsics, cam.intrinsics, cam.pan_rad, cam.tilt_rad,
                             pos->pan_rad, pos->tilt_rad, o_.scene_near_m, o_.scene_far_m, 96);
  auto spot = plant_.find_spot(seg, stop);
  if (!spot) return log("warn", "spot: " + spot.status().to_string());
  state_.detected_spot = Pixel{spot->x(), spot->y()};
  if (auto tri = geom::triangulate_spot(calib_.extrinsics, cam.intrinsics, cam.pan_rad,
                                        cam.tilt_rad, pos->pan_rad, pos->tilt_rad, *spot))
    last_spot_ = *tri;
}

void Engine::execute(const Command& command, std::stop_token stop) {
  audio_->before_command(command);  // another action ends manual listening
  std::visit(
      [&](const auto& c) {
        using T = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<T, MovePtu>) {
          do_move_ptu({c.pan_rad, c.tilt_rad}, stop);
        } else if constexpr (std::is_same_v<T, MovePtz>) {
          if (devices_.camera) {
            Status s = devices_.camera->move_to(c.pan_rad, c.tilt_rad);
            if (s.ok()) s = devices_.camera->set_zoom(c.zoom_position);
            if (!s.ok()) log("error", "camera: " + s.to_string());
          }
        } else if constexpr (std::is_same_v<T, Wizard>) {
          wizard().execute(c, stop);
        } else if constexpr (std::is_same_v<T, WizardPick>) {
          wizard().pick(c, stop);
        } else if constexpr (std::is_same_v<T, Focus>) {
          do_focus(c.strategy, stop);
        } else if constexpr (std::is_same_v<T, SetFocusStep>) {
          if (devices_.ldv)
            if (Status s = devices_.ldv->set_focus_step(c.step); !s.ok())
              log("error", "focus: " + s.to_string());
        } else if constexpr (std::is_same_v<T, SetLaser>) {
          if (devices_.ldv)
            if (Status s = devices_.ldv->set_laser(c.on); !s.ok())
              log("error", "laser: " + s.to_string());
        } else if constexpr (std::is_same_v<T, SetVelocityRange>) {
          if (devices_.ldv)
            if (Status s = devices_.ldv->set_velocity_range(c.mm_s_per_v); !s.ok())
              log("error", "velocity range: " + s.to_string());
          audio_->sync_velocity_range();  // the range the LDV now reports scales the audio
        } else if constexpr (std::is_same_v<T, AddNoGoZone>) {
          interlock_.add_no_go({c.rect_px, camera_pose(), std::numeric_limits<double>::infinity(),
                                "no-go " + std::to_string(interlock_.no_go_zones().size() + 1)});
          log("info", "no-go zone added");
        } else if constexpr (std::is_same_v<T, ClearNoGoZones>) {
          interlock_.clear_no_go();
          log("info", "no-go zones cleared");
        } else if constexpr (std::is_same_v<T, PickSurface>) {
          do_pick(c, stop);
        } else if constexpr (std::is_same_v<T, SeedLaserSpot>) {
          do_seed(c, stop);
        } else if constexpr (std::is_same_v<T, SetAutomatic>) {
          state_.automatic = c.on;
          log("info", c.on ? "automatic mode on" : "automatic mode off");
          if (c.on) do_mission(stop);
        } else if constexpr (std::is_same_v<T, CancelCurrent>) {
          log("info", "cancelled");
        } else if constexpr (std::is_same_v<T, SetPlayback>) {
          audio_->set_playback(c, state_.audio);
        } else if constexpr (std::is_same_v<T, StartRecording>) {
          audio_->start_recording(c, state_.audio, state_.devices);
        } else if constexpr (std::is_same_v<T, StopRecording>) {
          audio_->stop_recording(state_.audio);
        } else {
          log("warn", "command not handled by the control engine yet");
        }
      },
      command);
}

// The calibration wizard, made on its first command (it runs on the engine thread).
EngineWizard& Engine::wizard() {
  if (wizard_) return *wizard_;
  wizard_ = [&] {
    EngineWizardHost wizard_host;  // the calibration wizard's view of the engine
    wizard_host.devices = devices_;
    wizard_host.move_ptu = [this](geom::PanTilt target, std::stop_token stop) {
      return plant_.move_ptu(target, stop);
    };
    wizard_host.calibration = [this]() -> const geom::RigCalibration& { return calib_; };
    wizard_host.use_calibration = [this](const geom::RigCalibration& c) { use_calibration(c); };
    wizard_host.publish = [this] { publish(false); };
    wizard_host.log = [this](const std::string& l, const std::string& t) { log(l, t); };
    wizard_host.view = &state_.wizard;
    return std::make_unique<EngineWizard>(std::move(wizard_host), o_.wizard);
  }();
  return *wizard_;
}

// The calibration wizard's Load: pointing, focusing, the interlock and the mission use it from now.
void Engine::use_calibration(const geom::RigCalibration& calibration) {
  calib_ = calibration;
  interlock_.set_rig(calib_.extrinsics);
  plant_.set_focus_law(calib_.focus);
  focus_memory_ = FocusMemory{};  // its offsets were from the old focus law
  last_spot_.reset();             // triangulated with the old rig
  log("info", "calibration now: " + calib_.source);
}

}  // namespace ldv::control
