// The demo link: a fabricated engine for UI development (see demo_link.h). Every number here is
// made up to look like the paper's 30 m corridor; nothing is measured.
#include "ldv/ui/demo_link.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <random>

namespace ldv::ui {

using control::Pixel;

constexpr const char* kWizardSteps[] = {"intrinsics", "extrinsics", "focus curve", "validation",
                                        "save"};

struct DemoSurface {
  const char* label;
  std::vector<cv::Point> outline;
  cv::Scalar bgr;
  int best_step;
  int peak_level;
  double distance_m;
};

struct DemoWorld {
  control::Snapshot s;
  cv::Mat background;
  std::vector<DemoSurface> surfaces;
  std::mt19937 rng{7};
  // Laser and mission.
  Pixel spot{480, 300}, target{480, 300};
  std::string phase = "idle";
  int phase_ticks = 0;
  int focus_centre = 2786, focus_peak = 12;
  double focus_distance_m = 30.0;
  int surface_index = -1;  // which candidate is being measured (-1: an arbitrary click)
  int automatic_next = 0;
  std::vector<int> focus_plan;  // steps still to sample
  int builtin_ticks = 0;
  int wizard_step = 0;
  double audio_phase = 0;

  DemoWorld() { build_scene(); }

  void log(const std::string& level, const std::string& text) {
    s.log.push_back({s.device_time_s, level, text});
    if (s.log.size() > 200) s.log.erase(s.log.begin());
  }

  void build_scene() {
    const int w = 960, h = 540;
    background = cv::Mat(h, w, CV_8UC3, cv::Scalar(70, 72, 74));
    auto poly = [](std::initializer_list<cv::Point> p) { return std::vector<cv::Point>(p); };
    // Corridor in perspective: back wall, side walls, floor, ceiling; then objects.
    surfaces = {
        {"L1",
         poly({{360, 140}, {600, 140}, {600, 360}, {360, 360}}),
         {150, 160, 170},
         2786,
         12,
         30.26},
        {"L4", poly({{0, 0}, {360, 140}, {360, 360}, {0, 540}}), {120, 130, 140}, 2410, 11, 23.16},
        {"L9",
         poly({{960, 0}, {600, 140}, {600, 360}, {960, 540}}),
         {90, 110, 135},
         2642,
         12,
         26.14},
        {"L2",
         poly({{380, 170}, {440, 170}, {440, 300}, {380, 300}}),
         {185, 185, 180},
         2758,
         12,
         28.56},
        {"L3",
         poly({{520, 290}, {585, 290}, {585, 352}, {520, 352}}),
         {130, 120, 105},
         2745,
         18,
         30.26},
        {"L8",
         poly({{640, 150}, {760, 105}, {760, 260}, {640, 280}}),
         {60, 80, 55},
         2750,
         11,
         29.88},
    };
    cv::fillConvexPoly(background, poly({{0, 540}, {360, 360}, {600, 360}, {960, 540}}),
                       cv::Scalar(55, 58, 62));
    cv::fillConvexPoly(background, poly({{0, 0}, {360, 140}, {600, 140}, {960, 0}}),
                       cv::Scalar(95, 95, 98));
    for (const auto& sf : surfaces) cv::fillPoly(background, std::vector{sf.outline}, sf.bgr);
    // Some texture so the feed is not flat.
    cv::Mat noise(h, w, CV_8UC3);
    cv::randn(noise, cv::Scalar(0, 0, 0), cv::Scalar(6, 6, 6));
    background += noise;
    for (int x = 380; x < 600; x += 40)
      cv::line(background, {x, 140}, {x, 360}, cv::Scalar(135, 145, 155), 1);

    s.regions.clear();
    s.candidates.clear();
    int id = 0;
    for (const auto& sf : surfaces) {
      control::Region r;
      r.id = ++id;
      cv::Point2d c(0, 0);
      for (const auto& p : sf.outline) {
        r.outline.push_back({static_cast<double>(p.x), static_cast<double>(p.y)});
        c += cv::Point2d(p);
      }
      c *= 1.0 / static_cast<double>(sf.outline.size());
      r.centroid = {c.x, c.y};
      r.area_px = cv::contourArea(sf.outline);
      s.regions.push_back(r);
      control::Candidate cand;
      cand.label = sf.label;
      cand.aim = r.centroid;
      cand.score = 0.3 + 0.1 * id;
      s.candidates.push_back(cand);
    }
    std::sort(s.candidates.begin(), s.candidates.end(),
              [](const auto& a, const auto& b) { return a.label < b.label; });
    auto& d = s.devices;
    d.camera_status = d.ptu_status = d.ldv_status = d.audio_status = "ok";
    d.ptu_pan_min_rad = -2.79;
    d.ptu_pan_max_rad = 2.79;
    d.ptu_tilt_min_rad = -0.82;
    d.ptu_tilt_max_rad = 0.52;
    d.focus_step = 2600;
    d.laser_on = true;
    d.ptz_zoom_position = 1200;
    s.audio.playing = true;
    s.audio.volume = 1.0;
    s.mission_phase = phase;
    log("info", "demo link: fabricated corridor scene (no engine, no devices)");
  }

  int surface_at(Pixel p) const {
    // Topmost surface containing the point (later entries are drawn on top).
    for (int i = static_cast<int>(surfaces.size()) - 1; i >= 0; --i)
      if (cv::pointPolygonTest(surfaces[i].outline, cv::Point2f(p.x_px, p.y_px), false) >= 0)
        return i;
    return -1;
  }

  void start_pointing(Pixel p) {
    target = p;
    surface_index = surface_at(p);
    const DemoSurface* sf = surface_index >= 0 ? &surfaces[surface_index] : nullptr;
    focus_centre = sf ? sf->best_step : 2700;
    focus_peak = sf ? sf->peak_level : 8;
    focus_distance_m = sf ? sf->distance_m : 27.0;
    phase = "pointing";
    phase_ticks = 0;
    s.focus_curve.clear();
    s.distance_m.reset();
    s.distance_error_m.reset();
    char text[96];
    std::snprintf(text, sizeof text, "pointing at (%.0f, %.0f) px%s%s", p.x_px, p.y_px,
                  sf ? " on " : "", sf ? sf->label : "");
    log("info", text);
  }

  int level_at(int step) {
    std::normal_distribution<double> n(0.0, 0.6);
    const double x = (step - focus_centre) / 11.0;
    return std::max(0, static_cast<int>(std::lround(focus_peak * std::exp(-x * x) + n(rng))));
  }

  void start_focus(control::FocusStrategy strategy) {
    s.focus_curve.clear();
    focus_plan.clear();
    if (strategy == control::FocusStrategy::builtin) {
      builtin_ticks = 150;  // the device's sweep is slow (15 s in the paper; shortened here)
      s.devices.autofocus_running = true;
      s.devices.autofocus_progress = 0;
      phase = "focusing (device)";
      log("info", "device autofocus started");
      return;
    }
    // Coarse points around the predicted step, then every step around the best (Fig. 5).
    const int predicted = focus_centre + 40;
    for (int i = -4; i <= 4; ++i) focus_plan.push_back(predicted + 30 * i);
    phase = strategy == control::FocusStrategy::fast ? "focusing (fast)" : "focusing (paper)";
    log("info", phase + " around step " + std::to_string(predicted));
  }

  void apply(const control::Command& cmd) {
    std::visit([this](const auto& c) { on(c); }, cmd);
  }
  void on(const control::PickSurface& c) {
    start_pointing({c.x_px, c.y_px});
    s.predicted_spot = target;
  }
  void on(const control::SeedLaserSpot& c) {
    spot = {c.x_px, c.y_px};
    log("info", "laser seed at (" + std::to_string(static_cast<int>(c.x_px)) + ", " +
                    std::to_string(static_cast<int>(c.y_px)) + ")");
  }
  void on(const control::AddNoGoZone& c) {
    s.no_go_zones.push_back(c.rect_px);
    log("info", "no-go zone added (" + std::to_string(s.no_go_zones.size()) + " total)");
  }
  void on(const control::ClearNoGoZones&) {
    s.no_go_zones.clear();
    log("info", "no-go zones cleared");
  }
  void on(const control::SetAutomatic& c) {
    s.automatic = c.on;
    automatic_next = 0;
    log("info", c.on ? "automatic mode on" : "automatic mode off");
  }
  void on(const control::CancelCurrent&) {
    phase = "idle";
    focus_plan.clear();
    builtin_ticks = 0;
    s.devices.autofocus_running = false;
    log("warn", "cancelled");
  }
  void on(const control::MovePtz& c) {
    s.devices.ptz_pan_rad = c.pan_rad;
    s.devices.ptz_tilt_rad = c.tilt_rad;
    s.devices.ptz_zoom_position = c.zoom_position;
    log("info", "PTZ moved");
  }
  void on(const control::MovePtu& c) {
    auto& d = s.devices;
    if (c.pan_rad < d.ptu_pan_min_rad || c.pan_rad > d.ptu_pan_max_rad ||
        c.tilt_rad < d.ptu_tilt_min_rad || c.tilt_rad > d.ptu_tilt_max_rad) {
      d.ptu_status = "move outside the PTU limits refused";
      log("error", "PTU: " + d.ptu_status);
      return;
    }
    d.ptu_status = "ok";
    d.ptu_pan_rad = c.pan_rad;
    d.ptu_tilt_rad = c.tilt_rad;
    log("info", "PTU moved");
  }
  void on(const control::Focus& c) { start_focus(c.strategy); }
  void on(const control::SetFocusStep& c) {
    s.devices.focus_step = std::clamp(c.step, s.devices.focus_min_step, s.devices.focus_max_step);
  }
  void on(const control::SetLaser& c) {
    s.devices.laser_on = c.on;
    log("info", c.on ? "laser on" : "laser off");
  }
  void on(const control::SetVelocityRange& c) {
    s.devices.velocity_range_mm_s_per_v = c.mm_s_per_v;
  }
  void on(const control::SetPlayback& c) {
    s.audio.muted = c.muted;
    s.audio.volume = c.volume;
  }
  void on(const control::StartRecording& c) {
    if (c.path_stem.empty()) {
      log("error", "recording: empty file name");
      return;
    }
    s.audio.recording = true;
    s.audio.recording_path = c.path_stem + "_audio.wav (demo: not written)";
    log("info", "recording (demo link writes no file)");
  }
  void on(const control::StopRecording&) {
    s.audio.recording = false;
    log("info", "recording stopped");
  }
  void on(const control::Wizard& c) {
    auto& w = s.wizard;
    using A = control::WizardAction;
    switch (c.action) {
      case A::start:
        w = {};
        w.active = true;
        wizard_step = 0;
        break;
      case A::next: wizard_step = std::min(4, wizard_step + 1); break;
      case A::back: wizard_step = std::max(0, wizard_step - 1); break;
      case A::accept: w.progress = 1.0; break;
      case A::abort:
        w = {};
        log("warn", "calibration aborted");
        return;
      case A::save:
      case A::load:
        w.last_error = "demo link: no calibration " +
                       std::string(c.action == A::save ? "saved" : "loaded") + " ('" + c.path +
                       "')";
        log("error", w.last_error);
        return;
    }
    if (!w.active) return;
    if (c.action != A::accept) {
      w.step = kWizardSteps[wizard_step];
      w.progress = 0;
      w.residuals.clear();
      w.instruction = wizard_step == 1 ? "click the laser spot on the live view at 7 or more poses"
                                       : "follow the step, then Accept";
    }
    log("info", "calibration: " + w.step);
  }
  void on(const control::WizardPick& c) {
    auto& w = s.wizard;
    if (!w.active) {
      log("warn", "calibration pick ignored: wizard not running");
      return;
    }
    w.residuals.push_back(std::hypot(c.x_px - spot.x_px, c.y_px - spot.y_px) * 0.05 + 0.2);
    w.progress = std::min(1.0, static_cast<double>(w.residuals.size()) / 7.0);
  }

  void advance_mission() {
    ++phase_ticks;
    if (phase == "pointing") {
      // Each tick turns part of the remaining angle (Fig. 6's 1/m rule, m = 5 here).
      spot.x_px += (target.x_px - spot.x_px) / 5.0;
      spot.y_px += (target.y_px - spot.y_px) / 5.0;
      if (std::hypot(target.x_px - spot.x_px, target.y_px - spot.y_px) < 1.0) {
        spot = target;
        start_focus(control::FocusStrategy::fast);
      }
    } else if (!focus_plan.empty()) {
      const int step = focus_plan.front();
      focus_plan.erase(focus_plan.begin());
      s.devices.focus_step = step;
      s.focus_curve.push_back({step, level_at(step)});
      const bool coarse_done = focus_plan.empty() && s.focus_curve.size() == 9;
      if (coarse_done) {
        const auto best =
            *std::max_element(s.focus_curve.begin(), s.focus_curve.end(),
                              [](const auto& a, const auto& b) { return a.level < b.level; });
        for (int i = -8; i <= 8; ++i) focus_plan.push_back(best.step + i);
      } else if (focus_plan.empty()) {
        finish_focus();
      }
    } else if (builtin_ticks > 0) {
      --builtin_ticks;
      auto& d = s.devices;
      d.autofocus_progress = 1.0 - builtin_ticks / 150.0;
      const int step = d.focus_min_step + static_cast<int>(d.autofocus_progress *
                                                           (d.focus_max_step - d.focus_min_step));
      d.focus_step = step;
      s.focus_curve.push_back({step, level_at(step)});
      if (builtin_ticks == 0) {
        d.autofocus_running = false;
        finish_focus();
      }
    } else if (phase == "idle" && s.automatic && !s.candidates.empty()) {
      if (automatic_next < static_cast<int>(s.candidates.size())) {
        const auto& c = s.candidates[automatic_next++];
        start_pointing(c.aim);
        s.predicted_spot = target;
      } else {
        auto best = std::max_element(s.candidates.begin(), s.candidates.end(),
                                     [](const auto& a, const auto& b) {
                                       return a.level.value_or(-1) < b.level.value_or(-1);
                                     });
        for (auto& c : s.candidates) c.chosen = &c == &*best;
        start_pointing(best->aim);
        s.predicted_spot = target;
        s.automatic = false;
        log("info", "automatic: chose " + best->label);
      }
    }
  }

  void finish_focus() {
    const auto best =
        *std::max_element(s.focus_curve.begin(), s.focus_curve.end(),
                          [](const auto& a, const auto& b) { return a.level < b.level; });
    s.devices.focus_step = best.step;
    s.distance_m = focus_distance_m + 0.01 * (best.step - focus_centre);
    s.distance_error_m = 0.24;
    phase = "listening";
    if (surface_index >= 0) {
      for (auto& c : s.candidates)
        if (c.label == surfaces[surface_index].label) {
          c.measured = true;
          c.distance_m = s.distance_m;
          c.distance_error_m = s.distance_error_m;
          c.focus_step = best.step;
          c.level = best.level;
        }
    }
    log("info",
        "focused: level " + std::to_string(best.level) + " at step " + std::to_string(best.step));
    if (s.automatic) phase = "idle";
  }

  void advance_audio() {
    auto& a = s.audio;
    const bool listening = phase == "listening" && s.devices.laser_on;
    const double amp = listening ? 0.5 : 0.03;
    a.waveform.resize(800);
    std::normal_distribution<double> n(0.0, 0.02);
    for (auto& x : a.waveform) {
      audio_phase += 2 * M_PI * 140.0 / 8000.0;
      const double env = 0.6 + 0.4 * std::sin(audio_phase * 0.013);
      x = static_cast<float>(amp * env * (std::sin(audio_phase) + 0.5 * std::sin(2 * audio_phase)) +
                             n(rng));
    }
    a.spectrum_db.resize(128);
    for (std::size_t i = 0; i < a.spectrum_db.size(); ++i) {
      const double f = 8000.0 * static_cast<double>(i) / 128.0;
      double v = -95 + 5 * std::sin(static_cast<double>(i) * 1.7 + s.tick * 0.3);
      if (listening)
        for (int k = 1; k < 12; ++k)
          v = std::max(v, -30.0 - 3.0 * k - 0.05 * std::abs(f - 140.0 * k) * 4.0 +
                              6 * std::sin(s.tick * 0.2 + k));
      a.spectrum_db[i] = static_cast<float>(v);
    }
    double rms = 0;
    for (float x : a.waveform) rms += x * x;
    rms = std::sqrt(rms / static_cast<double>(a.waveform.size()));
    a.level_dbfs = 20 * std::log10(std::max(1e-6, rms));
    a.snr_db = listening ? 18.0 : 1.0;
    a.quality_estimate = listening ? 0.72 : 0.05;
  }

  cv::Mat render_frame() const {
    cv::Mat f = background.clone();
    // The person walking in front of the back wall.
    const double t = s.device_time_s;
    const int px = 430 + static_cast<int>(110 * std::sin(t / 4.0));
    cv::rectangle(f, {px, 210}, {px + 50, 370}, cv::Scalar(70, 95, 150), cv::FILLED);
    cv::circle(f, {px + 25, 195}, 18, cv::Scalar(110, 140, 190), cv::FILLED);
    if (s.devices.laser_on) {
      cv::circle(f, cv::Point(static_cast<int>(spot.x_px), static_cast<int>(spot.y_px)), 4,
                 cv::Scalar(40, 40, 255), cv::FILLED);
      cv::circle(f, cv::Point(static_cast<int>(spot.x_px), static_cast<int>(spot.y_px)), 2,
                 cv::Scalar(200, 200, 255), cv::FILLED);
    }
    return f;
  }

  control::SnapshotPtr tick(double dt_s) {
    ++s.tick;
    s.device_time_s += dt_s;
    s.engine_ticks_per_s = 1.0 / dt_s;
    advance_mission();
    advance_audio();
    s.mission_phase = phase;
    s.devices.signal_level =
        s.devices.laser_on && !s.focus_curve.empty() ? level_at(s.devices.focus_step) : 0;
    s.frame_bgr = render_frame();
    s.frame_sequence = s.tick;
    s.detected_spot = s.devices.laser_on ? std::optional<Pixel>(spot) : std::nullopt;
    if (phase == "pointing") {
      s.epipolar_segment = {{target.x_px - 90, target.y_px + 25},
                            {target.x_px + 90, target.y_px - 25}};
    } else {
      s.epipolar_segment.clear();
    }
    const double px = 430 + 110 * std::sin(s.device_time_s / 4.0);
    s.tracks = {{1, {px - 2, 175}, {px + 52, 372}}};
    return std::make_shared<const control::Snapshot>(s);
  }
};

DemoLink::DemoLink(bool threaded, double ticks_per_s)
    : world_(std::make_unique<DemoWorld>()), tick_period_s_(1.0 / ticks_per_s) {
  step();
  if (threaded) {
    thread_ = std::jthread([this](std::stop_token stop) {
      auto next = std::chrono::steady_clock::now();
      const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(tick_period_s_));
      while (!stop.stop_requested()) {
        next += period;
        std::this_thread::sleep_until(next);
        step();
      }
    });
  }
}

DemoLink::~DemoLink() {
  thread_.request_stop();
  if (thread_.joinable()) thread_.join();
}

control::SnapshotPtr DemoLink::latest() {
  return latest_.load();
}

void DemoLink::push(control::Command command) {
  std::lock_guard lock(queue_mutex_);
  queue_.push_back(std::move(command));
}

void DemoLink::step() {
  std::vector<control::Command> commands;
  {
    std::lock_guard lock(queue_mutex_);
    commands.swap(queue_);
  }
  for (const auto& c : commands) world_->apply(c);
  latest_.store(world_->tick(tick_period_s_));
}

}  // namespace ldv::ui
