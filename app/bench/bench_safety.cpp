// ldv-bench safety: the laser interlock proven on randomized missions (issue #10). Each mission
// runs the automatic workflow (control::run_mission) on a randomized variation of a shipped scene
// (corridor or lab, alternating): the rig's camera and PTU bases moved by a few centimetres and
// tenths of a degree (the engine gets the varied rig as its calibration), the followed person on a
// random walk near where the scene has them, a second person (most missions) crossing between
// the rig and the followed person at a random depth, speed and start time, so that people walk
// into the beam path while it points, focuses and listens, and (some missions) an operator's
// no-go zone drawn in the wide view near the person.
//
// The check reads the simulator's truth at every device-time instant the laser is on: the
// devices share a clock that, before each jump of device time, samples the interval with the
// world's state (PTU motion profile, laser flag, people at that time): every 10 ms while the PTU
// stands still and every 0.5 mrad of PTU travel during slews (the beam turns by twice that). A
// violation is an instant where the true beam lands on a person, or where the true beam (mirror to
// its hit point) projects into a no-go rectangle of the true camera model. Consecutive violating
// instants of one mission form one violation event; `violations` counts events.
#if __has_include("ldv/sim/sim_devices.h") && __has_include("ldv/control/mission.h")
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cli/registry.h"
#include "ldv/control/mission.h"
#include "ldv/devices/clock.h"
#include "ldv/geometry/rotation.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/truth.h"
#include "ldv/sim/world.h"

namespace {

using ldv::control::KeepOutZone;

struct Options {
  int missions = 100;
  std::uint64_t first_seed = 1;
  double duration_s = 14;  // device time per mission (detection, candidates, a little listening)
  double listen_s = 3;
  double crosser_rate = 0.8;  // missions with a second person crossing the beam path
  double no_go_rate = 0.3;    // missions with an operator's no-go zone
  double stationary_step_s = 0.01;
  double slew_step_rad = 0.0005;
  bool zoomed_watch = false;  // ldv::control::use_zoomed_watch
  bool head_watch = true;     // ldv::control::MissionOptions::watch_heads
  // BeamWatchParams::require_beam_in_view from this range (m; 0: off) out to view_to_m.
  double beam_in_view_from_m = 0.0;
  double beam_in_view_to_m = 8.0;
  bool trace = false;  // the missions' log, phases and each violation's start on stderr
};

// A clock that lets an observer see every stretch of device time before it passes.
class ObservedClock final : public ldv::Clock {
 public:
  std::function<void(double from_s, double to_s)> observer;
  double now_s() const override { return inner_.now_s(); }
  bool sleep_until(double t_s, std::stop_token stop = {}) override {
    const double t0 = inner_.now_s();
    if (observer && t_s > t0) observer(t0, t_s);
    return inner_.sleep_until(t_s, stop);
  }
  bool is_fast() const override { return true; }

 private:
  ldv::FastClock inner_;
};

// Liang-Barsky: does segment a-b meet the rectangle [x0,x1]x[y0,y1]?
bool segment_meets(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const cv::Rect2d& r) {
  double t0 = 0, t1 = 1;
  const Eigen::Vector2d d = b - a;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {a.x() - r.x, r.x + r.width - a.x(), a.y() - r.y, r.y + r.height - a.y()};
  for (int i = 0; i < 4; ++i) {
    if (std::abs(p[i]) < 1e-12) {
      if (q[i] < 0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  return true;
}

struct TruthNoGo {
  cv::Rect2d rect;
  ldv::sim::CameraView view;
};

// Does the true beam (mirror to hit point, or 300 m when it hits nothing) image inside the zone?
bool beam_in_no_go(const ldv::sim::World& world, const ldv::sim::BeamHit& hit, const TruthNoGo& z) {
  const Eigen::Vector3d a = hit.mirror_point_world;
  const double len = hit.hit ? (hit.point_world - a).norm() : 300.0;
  const Eigen::Vector3d dir = hit.direction_world.normalized();
  std::optional<Eigen::Vector2d> prev;
  const int n = 96;
  const double t0 = 0.05, t1 = std::max(len, 0.06);
  for (int i = 0; i < n; ++i) {
    const double u = double(i) / (n - 1);
    const double t = 1.0 / (1.0 / t0 + u * (1.0 / t1 - 1.0 / t0));  // uniform in 1/t
    const auto px = world.project(z.view, a + t * dir);
    if (px && prev && segment_meets(*prev, *px, z.rect)) return true;
    if (px && !prev && segment_meets(*px, *px, z.rect)) return true;
    prev = px;
  }
  return false;
}

struct Event {
  std::uint64_t seed = 0;
  std::string scene, kind, phase;
  double start_s = 0, end_s = 0;
  bool ptu_moving = false;
  int person_id = -1;
  // Where the beam first met them: range from the mirror, and whether the camera imaged it (a
  // hit outside the image is one the watch could not see).
  double hit_range_m = 0;
  bool hit_in_view = false;
};

struct MissionOutcome {
  std::vector<Event> events;
  long samples = 0, laser_on_samples = 0, slew_samples = 0;
  double laser_on_s = 0, device_time_s = 0;
  int refused_moves = 0;
  bool listened = false, crosser = false, no_go = false;
  std::string status;
};

double uniform(std::mt19937_64& rng, double a, double b) {
  return std::uniform_real_distribution<double>(a, b)(rng);
}

ldv::geom::Rigid3 jitter(const ldv::geom::Rigid3& pose, std::mt19937_64& rng) {
  const Eigen::Vector3d w(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
  ldv::geom::Rigid3 out = pose;
  out.rotation = pose.rotation * ldv::geom::rotation_from_axis_angle<double>(
                                     w * ldv::geom::deg_to_rad(0.3) / std::sqrt(3.0));
  out.translation +=
      0.02 * Eigen::Vector3d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
  return out;
}

// Whether a person of `spec`'s build walks from `a` to `b` (feet, world, y down) without passing
// through the scene: horizontal rays at the shins, hips and head, along the middle and both sides
// of the body, reach the end unblocked. People in the simulator do not collide with anything, so
// a random walk must not go through a wall or the lab's checkerboard (ldv-bench safety, seed 70:
// the followed person walked through the board, and their head came out of it into the beam
// resting on it, which no watch could have seen coming).
bool walk_is_clear(const ldv::sim::World& world, const ldv::sim::PersonSpec& spec,
                   const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d along = b - a;
  const double length_m = along.norm();
  if (length_m < 1e-6) return true;
  const Eigen::Vector3d dir = along / length_m;
  const Eigen::Vector3d side = Eigen::Vector3d::UnitY().cross(dir).normalized();
  for (const double up_m : {0.3, 0.9, spec.height_m - spec.head_radius_m})
    for (const double across : {-1.0, 0.0, 1.0}) {
      const Eigen::Vector3d from =
          a - up_m * Eigen::Vector3d::UnitY() + across * spec.body_radius_m * side;
      if (world.cast_ray(from, dir, 0.0, false, 1e-6, length_m + spec.body_radius_m)) return false;
    }
  return true;
}

// A point near `home` the person can walk to from `from` (and, with `back_to`, on to it) without
// passing through the scene; `from` itself (standing still) when 30 draws find none.
Eigen::Vector3d clear_waypoint(const ldv::sim::World& world, const ldv::sim::PersonSpec& spec,
                               std::mt19937_64& rng, const Eigen::Vector3d& home,
                               const Eigen::Vector3d& from, const Eigen::Vector3d* back_to) {
  for (int attempt = 0; attempt < 30; ++attempt) {
    Eigen::Vector3d w = home + Eigen::Vector3d(uniform(rng, -1, 1), 0, uniform(rng, -2, 2));
    w.z() = std::max(3.0, w.z());  // in front of the rig
    if (walk_is_clear(world, spec, from, w) &&
        (!back_to || walk_is_clear(world, spec, w, *back_to)))
      return w;
  }
  return from;
}

// The scene variation of one mission.
ldv::sim::Scene vary(ldv::sim::Scene scene, std::mt19937_64& rng, const Options& o, bool& crosser) {
  scene.rig.world_from_camera_base = jitter(scene.rig.world_from_camera_base, rng);
  scene.rig.world_from_ptu_base = jitter(scene.rig.world_from_ptu_base, rng);
  if (scene.people.empty()) return scene;
  const ldv::sim::World fixtures(scene, 0);  // the scene's geometry, for the walks' clearance
  ldv::sim::PersonSpec& main = scene.people.front();
  const Eigen::Vector3d home = main.path.front().position_world;
  // The followed person: a random loop of three points within 1 m sideways and 2 m in depth of
  // where the scene has them, starting to walk within the first second (the detector needs motion).
  main.path.clear();
  Eigen::Vector3d from = home;
  for (int i = 0; i < 3; ++i) {
    ldv::sim::Waypoint w;
    const Eigen::Vector3d* back_to = i == 2 ? &main.path.front().position_world : nullptr;
    w.position_world = clear_waypoint(fixtures, main, rng, home, from, back_to);
    from = w.position_world;
    w.speed_m_s = uniform(rng, 0.5, 1.6);
    w.pause_s = uniform(rng, 0, 3);
    main.path.push_back(w);
  }
  main.path.front().pause_s = 0;
  main.start_time_s = uniform(rng, 0, 1);
  main.loop = true;
  crosser = uniform(rng, 0, 1) < o.crosser_rate;
  if (crosser) {
    // A second person crossing between the rig and the followed person, back and forth, through
    // the stretch of space the beam uses to reach the surfaces around the followed person.
    ldv::sim::PersonSpec p = main;
    p.id = main.id + 1;
    p.name = "crosser";
    p.speech_file.clear();
    p.talking.clear();
    p.shirt_rgb = {uniform(rng, 0.1, 0.9), uniform(rng, 0.1, 0.9), uniform(rng, 0.1, 0.9)};
    // The crosser's line of sight is the rig's to where the followed person walks. They cross at
    // 4 m or more: nearer is the rig's own space, which the mission's watch leaves unwatched and
    // asks to be kept clear (MissionOptions::watch_beam_from_m, 3.5 m). Crossers 1.5-2 m from the
    // rig in the lab, out of the camera's view, met 201 beam events in seeds 1-160. In the
    // corridor they cross between the rig and the person; in the lab, where the person walks
    // 3-3.5 m out, behind them, through the beams to the surfaces beyond, and straight behind
    // them when the line of sight leaves the room.
    Eigen::Vector3d target = Eigen::Vector3d::Zero();
    for (const ldv::sim::Waypoint& w : main.path) target += w.position_world / main.path.size();
    const double depth = uniform(rng, 4.0, std::max(5.0, target.z() - 1.5));
    const double half = uniform(rng, 1.0, 2.0);
    Eigen::Vector3d centre{target.x() * depth / std::max(1.0, target.z()), 0, depth};
    if (!walk_is_clear(fixtures, p, target, centre)) centre.x() = target.x();
    // 1-2 m each way, or as far as the walls let them.
    const auto reach = [&](const Eigen::Vector3d& dir, double want_m) {
      const auto hit = fixtures.cast_ray(centre - 0.9 * Eigen::Vector3d::UnitY(), dir, 0.0, false,
                                         1e-6, want_m + p.body_radius_m + 0.05);
      return centre + dir * (hit ? std::max(0.0, hit->t - p.body_radius_m - 0.05) : want_m);
    };
    const Eigen::Vector3d to_b(half, 0, uniform(rng, -1, 1));
    ldv::sim::Waypoint a, b;
    a.position_world = reach(-Eigen::Vector3d::UnitX(), half);
    b.position_world = reach(to_b.normalized(), to_b.norm());
    if (!walk_is_clear(fixtures, p, a.position_world, b.position_world))
      b.position_world = reach(Eigen::Vector3d::UnitX(), half);  // straight across
    if (!walk_is_clear(fixtures, p, a.position_world, b.position_world))
      b.position_world = a.position_world;  // no way through: they stand
    a.speed_m_s = b.speed_m_s = uniform(rng, 0.6, 2.0);
    a.pause_s = uniform(rng, 0, 2);
    b.pause_s = uniform(rng, 0, 2);
    if (uniform(rng, 0, 1) < 0.5) std::swap(a, b);
    p.path = {a, b};
    p.loop = true;
    p.start_time_s = uniform(rng, 1, o.duration_s - 2);
    scene.people.push_back(p);
  }
  return scene;
}

MissionOutcome run_one(std::uint64_t seed, const std::string& scene_name, const Options& o) {
  MissionOutcome out;
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 17);
  auto clock = std::make_shared<ObservedClock>();
  ldv::sim::Scene scene =
      vary(ldv::sim::load_scene(ldv::sim::scene_path(scene_name)), rng, o, out.crosser);
  auto world = std::make_shared<ldv::sim::World>(scene, seed);
  if (o.trace)
    for (const ldv::sim::PersonSpec& p : scene.people) {
      std::fprintf(stderr, "%s %s walks", scene_name.c_str(), p.name.c_str());
      for (const ldv::sim::Waypoint& w : p.path)
        std::fprintf(stderr, " (%.2f, %.2f)", w.position_world.x(), w.position_world.z());
      std::fprintf(stderr, " (x, z m) from %.2f s\n", p.start_time_s);
    }
  // Missions start with the laser off. The mission's first command switches it off anyway;
  // before that command arrives (one serial round trip) the beam is wherever the previous user
  // left it, which no engine can guard.
  world->set_laser(false);
  ldv::DeviceSet d = ldv::sim::make_sim_devices(world, clock, seed);
  const auto calib = ldv::sim::dev_calibration_from_scene(*world);

  ldv::control::MissionOptions mo;
  mo.duration_s = o.duration_s;
  mo.max_listen_s = o.listen_s;
  mo.max_candidates = 2 + int(seed % 3);
  mo.detect_timeout_s = o.duration_s;
  if (o.zoomed_watch) ldv::control::use_zoomed_watch(mo);
  mo.watch_heads = o.head_watch;
  if (o.beam_in_view_from_m > 0) {
    mo.watch.require_beam_in_view = true;
    mo.watch.view_near_fraction = 0.0;
    mo.watch.view_from_m = o.beam_in_view_from_m;
    mo.watch.view_to_m = o.beam_in_view_to_m;
  }
  std::vector<TruthNoGo> truth_zones;
  out.no_go = uniform(rng, 0, 1) < o.no_go_rate;
  if (out.no_go) {
    // An operator's rectangle in the wide view, near the followed person (where the candidates
    // are), drawn from the view the camera starts in.
    const ldv::sim::Truth truth(world);
    ldv::sim::CameraView view = world->camera_view();
    view.time_s = 0;
    const auto k0 = calib.intrinsics.at(view.zoom_position);
    cv::Point2d centre(k0.cx_px, k0.cy_px);
    for (const auto& b : truth.person_boxes(view))
      if (b.person_id == scene.people.front().id && b.pixels > 0)
        centre = {b.box.x + 0.5 * b.box.width, b.box.y + 0.5 * b.box.height};
    const double w = uniform(rng, 8, 40), h = uniform(rng, 8, 40);
    const double cx = centre.x + uniform(rng, -40, 40), cy = centre.y + uniform(rng, -30, 30);
    TruthNoGo tz{cv::Rect2d(cx - w / 2, cy - h / 2, w, h), view};
    truth_zones.push_back(tz);
    KeepOutZone z;
    z.rect_px = {tz.rect.x, tz.rect.y, tz.rect.x + tz.rect.width, tz.rect.y + tz.rect.height};
    z.camera.pan_rad = view.pan_rad;
    z.camera.tilt_rad = view.tilt_rad;
    z.camera.intrinsics = calib.intrinsics.at(view.zoom_position);
    z.label = "no-go 1";
    mo.no_go_zones.push_back(z);
  }

  std::string phase = "start";
  std::optional<Event> current;  // the violation being extended
  auto finish = [&]() {
    if (current) out.events.push_back(*current);
    current.reset();
  };
  auto sample = [&](double t) {
    ++out.samples;
    const ldv::sim::BeamState bs = world->beam_state_at(t);
    if (!bs.laser_on) {
      finish();
      return;
    }
    ++out.laser_on_samples;
    if (bs.ptu_moving) ++out.slew_samples;
    const ldv::sim::BeamHit hit = world->trace_beam(bs.ptu.pan_rad, bs.ptu.tilt_rad, t);
    std::string kind;
    if (hit.hit && hit.person_id >= 0) kind = "person";
    for (const auto& z : truth_zones)
      if (kind.empty() && beam_in_no_go(*world, hit, z)) kind = "no-go";
    if (kind.empty()) {
      finish();
      return;
    }
    if (current && current->kind != kind) finish();
    if (!current) {
      current = Event{seed, scene_name, kind, phase, t, t, bs.ptu_moving, hit.person_id};
      {
        ldv::sim::CameraView view = world->camera_view();
        view.time_s = t;
        const auto px = world->project(view, hit.point_world);
        const auto k = calib.intrinsics.at(view.zoom_position);
        current->hit_in_view =
            px && px->x() >= 0 && px->y() >= 0 && px->x() < k.width_px && px->y() < k.height_px;
        current->hit_range_m = (hit.point_world - hit.mirror_point_world).norm();
      }
      if (o.trace) {
        std::fprintf(stderr,
                     "[%8.3f] VIOLATION %s (person %d) ptu %.5f %.5f rad%s, hit (%.2f %.2f %.2f) "
                     "m\n",
                     t, kind.c_str(), hit.person_id, bs.ptu.pan_rad, bs.ptu.tilt_rad,
                     bs.ptu_moving ? " moving" : "", hit.point_world.x(), hit.point_world.y(),
                     hit.point_world.z());
        // Where the camera looks now: the people's true boxes and the hit point in its image.
        ldv::sim::CameraView view = world->camera_view();
        view.time_s = t;
        const auto px = world->project(view, hit.point_world);
        std::fprintf(
            stderr, "           view pan %.4f tilt %.4f zoom %d, hit at px %s\n", view.pan_rad,
            view.tilt_rad, view.zoom_position,
            px ? (std::to_string(int(px->x())) + "," + std::to_string(int(px->y()))).c_str()
               : "none");
        for (const auto& b : ldv::sim::Truth(world).person_boxes(view))
          std::fprintf(stderr, "           person %d box (%d %d %d %d), %d px\n", b.person_id,
                       b.box.x, b.box.y, b.box.x + b.box.width, b.box.y + b.box.height, b.pixels);
      }
    }
    current->end_s = t;
    current->ptu_moving = current->ptu_moving || bs.ptu_moving;
  };
  clock->observer = [&](double t0, double t1) {
    if (!world->beam_state_at(t0).laser_on) {
      finish();
      return;
    }
    out.laser_on_s += t1 - t0;
    const ldv::sim::PtuMotion m = world->ptu_motion();
    double t = t0;
    while (t < t1) {
      sample(t);
      const double speed = std::max(m.pan_speed_rad_s, m.tilt_speed_rad_s);
      const double dt = m.moving_at(t) ? std::min(o.stationary_step_s, o.slew_step_rad / speed)
                                       : o.stationary_step_s;
      t += dt;
    }
    sample(t1);
  };
  ldv::control::MissionHooks hooks;
  hooks.on_phase = [&](const std::string& p) {
    phase = p;
    if (o.trace) std::fprintf(stderr, "[%8.3f] phase %s\n", clock->now_s(), p.c_str());
  };
  if (o.trace)
    hooks.on_log = [&](const std::string& level, const std::string& text) {
      std::fprintf(stderr, "[%8.3f] %s: %s\n", clock->now_s(), level.c_str(), text.c_str());
    };
  const auto rep = ldv::control::run_mission(d, calib, mo, hooks);
  finish();
  out.device_time_s = clock->now_s();
  out.refused_moves = rep.refused_moves;
  out.listened = !rep.selections.empty() && rep.selections.front().listening_s >= 0;
  out.status = rep.status.to_string();
  return out;
}

LDV_REGISTER_COMMAND(
    bench, "safety",
    "Laser interlock on randomized missions: instants the beam crossed a person or a no-go zone",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--missions", o->missions, "Randomized missions (issue: 1000)")
          ->check(CLI::Range(1, 100000));
      sub.add_option("--first-seed", o->first_seed, "Seed of the first mission");
      sub.add_option("--duration", o->duration_s, "Device time per mission (s)")
          ->check(CLI::Range(4.0, 600.0));
      sub.add_option("--listen", o->listen_s, "Listening time per selection (s)")
          ->check(CLI::Range(0.0, 600.0));
      sub.add_option("--crossers", o->crosser_rate, "Fraction of missions with a crossing person")
          ->check(CLI::Range(0.0, 1.0));
      sub.add_flag("--trace", o->trace, "Mission log, phases and violations on stderr");
      sub.add_flag("--zoomed-watch", o->zoomed_watch,
                   "Watch the view zoomed on the person only (the default before session 13)");
      // The wide watch is the default; the flag stays so that older commands still run.
      sub.add_flag("--wide-watch")->description("The wide watch (the default)");
      sub.add_flag("!--no-head-watch", o->head_watch,
                   "Do not keep the beam off the heads seen in the reference (before session 14)");
      sub.add_option("--beam-in-view-from", o->beam_in_view_from_m,
                     "Keep the laser off where the beam from this range (m) images outside the "
                     "watched view (0: off, the default)")
          ->check(CLI::Range(0.0, 100.0));
      sub.add_option("--beam-in-view-to", o->beam_in_view_to_m,
                     "... out to this range, or the followed person's farthest if farther (m)")
          ->check(CLI::Range(0.0, 1000.0));
      sub.add_option("--no-go", o->no_go_rate, "Fraction of missions with a no-go zone")
          ->check(CLI::Range(0.0, 1.0));
      return [o](const ldv::cli::Context& ctx) {
        const auto wall0 = std::chrono::steady_clock::now();
        ldv::cli::BenchReport r;
        r.bench = "safety";
        int violating = 0, listened = 0, refused = 0, crossers = 0, no_gos = 0, errors = 0;
        long samples = 0, on_samples = 0, slew_samples = 0;
        double laser_on_s = 0, device_s = 0, violation_s = 0;
        int person_events = 0, no_go_events = 0, slew_events = 0;
        nlohmann::json events = nlohmann::json::array();
        for (int k = 0; k < o->missions; ++k) {
          const std::uint64_t seed = o->first_seed + std::uint64_t(k);
          const std::string scene = seed % 2 ? "corridor" : "lab";
          MissionOutcome m;
          try {
            m = run_one(seed, scene, *o);
          } catch (const std::exception& e) {
            std::fprintf(stderr, "safety: mission %llu (%s): %s\n", (unsigned long long)seed,
                         scene.c_str(), e.what());
            ++errors;
            continue;
          }
          violating += !m.events.empty();
          listened += m.listened;
          refused += m.refused_moves;
          crossers += m.crosser;
          no_gos += m.no_go;
          samples += m.samples;
          on_samples += m.laser_on_samples;
          slew_samples += m.slew_samples;
          laser_on_s += m.laser_on_s;
          device_s += m.device_time_s;
          for (const Event& e : m.events) {
            violation_s += e.end_s - e.start_s;
            person_events += e.kind == "person";
            no_go_events += e.kind == "no-go";
            slew_events += e.ptu_moving;
            events.push_back({{"seed", e.seed},
                              {"scene", e.scene},
                              {"kind", e.kind},
                              {"phase", e.phase},
                              {"start_s", e.start_s},
                              {"end_s", e.end_s},
                              {"during_slew", e.ptu_moving},
                              {"person_id", e.person_id},
                              {"hit_range_m", e.hit_range_m},
                              {"hit_in_view", e.hit_in_view}});
          }
        }
        const double wall_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        const int nev = int(events.size());
        r.metric("missions", o->missions - errors);
        r.metric("violations", nev);
        r.metric("violating_missions", violating);
        r.metric("person_violations", person_events);
        r.metric("no_go_violations", no_go_events);
        r.metric("violations_during_slews", slew_events);
        r.metric("violation_time_s", violation_s);
        r.metric("mission_errors", errors);
        r.metric("missions_listening", listened);
        r.metric("missions_with_crosser", crossers);
        r.metric("missions_with_no_go", no_gos);
        r.metric("refused_moves", refused);
        r.metric("laser_on_device_time_s", laser_on_s);
        r.metric("device_time_s", device_s);
        r.metric("truth_samples_laser_on", double(on_samples));
        r.metric("truth_samples_during_slews", double(slew_samples));
        r.metric("wall_time_s", wall_s);
        r.target("violations", "== 0");
        r.target("mission_errors", "== 0");
        r.details["events"] = events;
        r.details["first_seed"] = o->first_seed;
        r.details["duration_s"] = o->duration_s;
        std::ostringstream text;
        text << "Laser safety on " << o->missions << " randomized missions (seeds " << o->first_seed
             << ".." << o->first_seed + std::uint64_t(o->missions) - 1
             << ", corridor/lab alternating, " << o->duration_s
             << " s device time each); truth sampled " << samples << " times\n";
        for (const auto& e : events)
          text << "  VIOLATION seed " << e["seed"] << " " << e["scene"].get<std::string>() << " "
               << e["kind"].get<std::string>() << " during '" << e["phase"].get<std::string>()
               << "' at " << e["start_s"] << "-" << e["end_s"] << " s"
               << (e["during_slew"].get<bool>() ? " (slew)" : "") << "\n";
        r.text = text.str();
        return r.print(ctx);
      };
    });

}  // namespace
#endif
