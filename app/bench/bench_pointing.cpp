// ldv-bench pointing: the paper's incremental pointing and our model-based pointing on the
// simulated corridor and lab, through the same engine plant the workstation uses (PTU moves via
// the safety interlock, laser spot by laser on/off differencing along the epipolar segment,
// ldv_vision). Destinations are random pixels showing a static surface; each run starts from the
// previous destination's spot, so consecutive destinations on different surfaces are depth jumps.
// The calibration is built from the scene's rig ("scene rig (dev only)") until the calibration
// wizard's output is used here; the final error is measured against the simulator's truth.
#if __has_include("ldv/sim/truth.h") && __has_include("ldv/control/engine.h") && \
                                                      __has_include("ldv/vision/spot.h")
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <sstream>

#include "cli/registry.h"
#include "ldv/control/engine.h"
#include "ldv/control/interlock.h"
#include "ldv/control/pointing.h"
#include "ldv/sim/ldv_model.h"
#include "ldv/sim/render.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/truth.h"
#include "ldv/sim/world.h"

namespace {

using namespace ldv;

struct Options {
  std::uint64_t seed = 1;
  int destinations = 200;  // over both scenes
  int paper_destinations = 20;
  double focal_px = 2500;  // camera zoom chosen for this focal length
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(p * v.size())) - 1)];
}

// Each iteration with where the simulator says its beam really landed (truth, for diagnosis,
// cast at the pointing's end time, so a walking person may have moved since: `truth_spot_px`
// is null when the spot is outside the image or occluded from the camera; `truth_distance_m`
// is the beam's range to whatever it hit).
nlohmann::json history_json(const control::PointingOutcome& out, const sim::Truth& truth,
                            const sim::CameraView& view) {
  nlohmann::json h = nlohmann::json::array();
  for (const auto& it : out.history) {
    const auto spot = truth.spot(view, it.ptu.pan_rad, it.ptu.tilt_rad);
    h.push_back({{"ptu_deg", {geom::rad_to_deg(it.ptu.pan_rad), geom::rad_to_deg(it.ptu.tilt_rad)}},
                 {"aim_range_m", it.aim_range_m},
                 {"spot_px",
                  it.spot_px ? nlohmann::json{it.spot_px->x(), it.spot_px->y()} : nlohmann::json()},
                 {"distance_m", it.distance_m ? nlohmann::json(*it.distance_m) : nlohmann::json()},
                 {"error_px", it.error_px},
                 {"truth_spot_px",
                  spot.visible ? nlohmann::json{spot.pixel.x(), spot.pixel.y()} : nlohmann::json()},
                 {"truth_distance_m",
                  spot.hit.hit ? nlohmann::json(spot.hit.distance_m) : nlohmann::json()}});
  }
  return h;
}

// What the simulator's truth says about a destination, before any method runs: the surface the
// pixel shows and its range, and whether the LDV beam can put a visible spot there at all. The
// best count pair is searched in a 5 x 5 neighbourhood of the exact inverse-pointing angles (true
// rig) and judged with the truth spot (occlusion from the camera included); the spot's rendered
// peak and radius are for that pair at its true best focus. Destinations are never dropped for
// these: the classes only say which refusals are correct.
struct DestinationTruth {
  int surface_id = sim::kNoSurface;
  double camera_range_m = 0;              // camera to the point the pixel shows
  bool reachable = false;                 // some count pair puts a visible spot within tol + 0.5 px
  double best_reachable_px = 1e9;         // the best count pair's truth error (1e9: none visible)
  int beam_surface_id = sim::kNoSurface;  // what the beam at the best pair lands on
  double beam_distance_m = 0;
  double spot_peak = 0, spot_radius_px = 0;  // rendered at best focus
};

DestinationTruth destination_truth(const sim::Truth& truth, sim::Renderer& renderer,
                                   const sim::LevelModelParams& ldv_params,
                                   const sim::CameraView& view, const Eigen::Vector2d& dest,
                                   geom::PanTilt hint, double res_rad, double tol_px) {
  DestinationTruth t;
  const auto& world = truth.world();
  const geom::Ray3 ray =
      geom::camera_ray_in_ldv(truth.rig_extrinsics(), truth.intrinsics(view.zoom_position),
                              view.pan_rad, view.tilt_rad, dest);
  const Eigen::Vector3d o_w = truth.to_world(ray.origin);
  const Eigen::Vector3d d_w = (truth.to_world(ray.origin + ray.direction) - o_w).normalized();
  const auto hit = world.cast_ray(o_w, d_w, view.time_s, false);
  if (!hit) return t;
  t.surface_id = hit->id;
  t.camera_range_m = hit->t;
  const auto inv =
      geom::point_beam_at(truth.rig_extrinsics(), truth.to_ldv(hit->point_world), hint);
  if (!inv) return t;
  std::optional<geom::PanTilt> best;
  for (int dp = -2; dp <= 2; ++dp) {
    for (int dt = -2; dt <= 2; ++dt) {
      const geom::PanTilt c{(std::round(inv->ptu.pan_rad / res_rad) + dp) * res_rad,
                            (std::round(inv->ptu.tilt_rad / res_rad) + dt) * res_rad};
      const auto s = truth.spot(view, c.pan_rad, c.tilt_rad);
      if (!s.visible) continue;
      const double e = (s.pixel - dest).norm();
      if (e < t.best_reachable_px) t.best_reachable_px = e, best = c;
    }
  }
  t.reachable = t.best_reachable_px <= tol_px + 0.5;
  const geom::PanTilt at = best ? *best : inv->ptu;
  const auto b = truth.beam(at.pan_rad, at.tilt_rad, view.time_s);
  if (!b.hit) return t;
  t.beam_surface_id = b.surface_id;
  t.beam_distance_m = b.distance_m;
  sim::RenderOptions ro;
  ro.noise = false;
  ro.speckle = false;
  ro.draw_people = false;
  ro.beam = sim::BeamState{at, false, true,
                           static_cast<int>(std::lround(
                               sim::true_best_focus_step(b.distance_m, ldv_params.focus_table)))};
  (void)renderer.render(view, ro);
  t.spot_peak = renderer.last_spot().peak;
  t.spot_radius_px = renderer.last_spot().radius_px;
  return t;
}

struct MethodStats {
  int runs = 0, success = 0;
  std::vector<double> iterations, final_error_px, device_time_s;
  int jump_runs = 0, jump_success = 0;
  int converged_ok = 0;      // converged within tolerance + 0.5 px of the destination (truth)
  int unreachable = 0;       // truth: no count pair puts a visible spot there
  int correct_refusals = 0;  // unreachable and the method said it could not converge
  int best_pair = 0;         // converged on its best reachable count pair (outside tolerance)
  std::vector<double> final_error_reachable_px;  // runs other than correct refusals
  // Per scene (corridor, lab): runs, successes and depth-jump runs, to show the set covers both.
  std::map<std::string, std::array<int, 3>> per_scene;
};

LDV_REGISTER_COMMAND(
    bench, "pointing", "Paper's incremental vs our model-based laser pointing on the simulator",
    [](CLI::App& sub) -> cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--seed", o->seed, "Seed");
      sub.add_option("--destinations", o->destinations, "Destinations for ours (both scenes)")
          ->check(CLI::PositiveNumber);
      sub.add_option("--paper-destinations", o->paper_destinations,
                     "Destinations for the paper's method (slow: ~1/m per step)")
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--focal-px", o->focal_px, "Camera focal length to zoom to")
          ->check(CLI::PositiveNumber);
      return [o](const cli::Context& ctx) {
        cli::BenchReport r;
        r.bench = "pointing";
        std::ostringstream text;
        MethodStats ours, paper;
        nlohmann::json runs = nlohmann::json::array();
        std::mt19937 rng(static_cast<unsigned>(o->seed));
        for (const std::string scene : {"corridor", "lab"}) {
          std::shared_ptr<sim::World> world;
          auto clock = make_clock(true);
          DeviceSet d =
              sim::make_sim_devices_from_scene(sim::scene_path(scene), clock, o->seed, &world);
          if (!d.complete()) return 1;
          sim::Truth truth(world);
          int zoom = 0;
          while (zoom < 16384 && world->focal_px_at_zoom(zoom) < o->focal_px) zoom += 64;
          if (!d.camera->set_zoom(zoom).ok()) return 1;
          const auto calib = sim::dev_calibration_from_scene(*world);
          control::SafetyInterlock interlock(calib.extrinsics);
          control::DevicePlant plant(d, interlock, 0.5, calib.focus);
          (void)d.ldv->set_laser(true);
          const auto pos = d.camera->position();
          control::CameraPose cam{pos->pan_rad, pos->tilt_rad,
                                  calib.intrinsics.at(pos->zoom_position)};
          const sim::CameraView view{pos->pan_rad, pos->tilt_rad, pos->zoom_position, 0};
          const cv::Mat ids = truth.surface_id_map(view);
          sim::Renderer truth_renderer(world);
          const auto ldv_params = sim::LevelModelParams::from_scene(world->scene());
          std::uniform_real_distribution<double> ux(16, cam.intrinsics.width_px - 17),
              uy(16, cam.intrinsics.height_px - 17);
          const int n_ours =
              scene == "corridor" ? o->destinations / 2 : o->destinations - o->destinations / 2;
          const int n_paper = scene == "corridor"
                                  ? o->paper_destinations / 2
                                  : o->paper_destinations - o->paper_destinations / 2;
          std::optional<double> last_range;
          for (int i = 0; i < n_ours + n_paper; ++i) {
            const bool use_paper = i >= n_ours;
            Eigen::Vector2d dest;
            for (int tries = 0; tries < 500; ++tries) {
              dest = {ux(rng), uy(rng)};
              const int id = ids.at<int>(static_cast<int>(std::lround(dest.y())),
                                         static_cast<int>(std::lround(dest.x())));
              if (id >= 0 && id < sim::kPersonIdBase && id != sim::kBoardId) break;
            }
            // Truth for the report: is this a depth jump from where the spot is now?
            const auto ptu_now = d.ptu->position();
            const auto before = truth.spot(
                sim::CameraView{view.pan_rad, view.tilt_rad, view.zoom_position, clock->now_s()},
                ptu_now->pan_rad, ptu_now->tilt_rad);
            const geom::Ray3 ray = geom::camera_ray_in_ldv(truth.rig_extrinsics(),
                                                           truth.intrinsics(view.zoom_position),
                                                           view.pan_rad, view.tilt_rad, dest);
            const Eigen::Vector3d o_w = truth.to_world(ray.origin);
            const Eigen::Vector3d d_w =
                (truth.to_world(ray.origin + ray.direction) - o_w).normalized();
            const auto dest_hit = world->cast_ray(o_w, d_w, clock->now_s(), false);
            const bool jump = before.hit.hit && dest_hit &&
                              std::abs((before.hit.point_world - o_w).norm() - dest_hit->t) > 1.0;
            const DestinationTruth dt = destination_truth(
                truth, truth_renderer, ldv_params,
                sim::CameraView{view.pan_rad, view.tilt_rad, view.zoom_position, clock->now_s()},
                dest, *ptu_now, plant.ptu_resolution().pan_rad, use_paper ? 2.0 : 1.0);
            control::PointingRequest req;
            req.camera = cam;
            req.destination_px = dest;
            req.range_guess_m = last_range;
            req.near_m = 2.0;
            req.far_m = 250.0;  // the lab's back wall is at ~172 m
            const auto out = use_paper ? control::point_paper(plant, calib, *clock, req)
                                       : control::point_model(plant, calib, *clock, req);
            const auto p_after = d.ptu->position();
            const sim::CameraView view_now{view.pan_rad, view.tilt_rad, view.zoom_position,
                                           clock->now_s()};
            const auto after = truth.spot(view_now, p_after->pan_rad, p_after->tilt_rad);
            const double err = after.visible ? (after.pixel - dest).norm() : 1e9;
            MethodStats& st = use_paper ? paper : ours;
            const double tol = use_paper ? 2.0 : 1.0;
            // A success is a spot within tolerance + 0.5 px (truth) with the method saying it
            // converged, or - only where the truth confirms that no count pair puts a visible
            // spot at the destination (the beam meets a nearer surface first) - the method saying
            // it cannot converge. Such destinations stay in the set and are counted apart.
            const bool converged_ok = out.converged && err <= tol + 0.5;
            const bool refusal_ok = !dt.reachable && !out.converged && !out.accepted;
            const bool ok = converged_ok || refusal_ok;
            ++st.runs;
            st.success += ok;
            st.converged_ok += converged_ok;
            st.unreachable += !dt.reachable;
            st.correct_refusals += refusal_ok;
            st.best_pair += out.converged && out.note.rfind("converged (best", 0) == 0;
            if (!refusal_ok) st.final_error_reachable_px.push_back(std::min(err, 1e3));
            st.jump_runs += jump;
            st.jump_success += jump && ok;
            auto& sc = st.per_scene[scene];
            ++sc[0];
            sc[1] += ok;
            sc[2] += jump;
            st.iterations.push_back(out.iterations);
            st.final_error_px.push_back(std::min(err, 1e3));
            st.device_time_s.push_back(out.device_time_s);
            if (out.spot)
              last_range = (out.spot->point_in_ldv - calib.extrinsics.camera_t_in_ldv_m).norm();
            runs.push_back({{"scene", scene},
                            {"method", use_paper ? "paper" : "model"},
                            {"destination_px", {dest.x(), dest.y()}},
                            {"depth_jump", jump},
                            {"converged", out.converged},
                            {"success", ok},
                            {"correct_refusal", refusal_ok},
                            {"iterations", out.iterations},
                            {"final_error_px_truth", std::min(err, 1e3)},
                            {"device_time_s", out.device_time_s},
                            {"note", out.note},
                            {"history", history_json(out, truth, view_now)},
                            {"status", out.status.to_string()},
                            {"truth",
                             {{"surface_id", dt.surface_id},
                              {"camera_range_m", dt.camera_range_m},
                              {"reachable", dt.reachable},
                              {"best_reachable_px", std::min(dt.best_reachable_px, 1e3)},
                              {"beam_surface_id", dt.beam_surface_id},
                              {"beam_distance_m", dt.beam_distance_m},
                              {"spot_peak", dt.spot_peak},
                              {"spot_radius_px", dt.spot_radius_px}}}});
          }
        }
        std::ostringstream refusals;
        auto report = [&](const std::string& p, const MethodStats& s) {
          r.metric(p + "_success_rate", s.runs ? double(s.success) / s.runs : 0);
          r.metric(p + "_median_iterations", median(s.iterations));
          // Over the runs that should end on the destination (correct refusals have no spot there).
          r.metric(p + "_p99_final_error_px", percentile(s.final_error_reachable_px, 0.99));
          r.metric(p + "_p99_final_error_all_runs_px", percentile(s.final_error_px, 0.99));
          r.metric(p + "_converged_success_rate", s.runs ? double(s.converged_ok) / s.runs : 0);
          r.metric(p + "_unreachable_runs", s.unreachable);
          r.metric(p + "_correct_refusals", s.correct_refusals);
          r.metric(p + "_best_reachable_pair_runs", s.best_pair);
          r.metric(p + "_median_final_error_px", median(s.final_error_px));
          r.metric(p + "_median_device_time_s", median(s.device_time_s));
          r.metric(p + "_runs", s.runs);
          r.metric(p + "_depth_jump_runs", s.jump_runs);
          r.metric(p + "_depth_jump_success_rate",
                   s.jump_runs ? double(s.jump_success) / s.jump_runs : 0);
          for (const auto& [scene_name, c] : s.per_scene) {
            r.metric(p + "_" + scene_name + "_runs", c[0]);
            r.metric(p + "_" + scene_name + "_success_rate", c[0] ? double(c[1]) / c[0] : 0);
            r.metric(p + "_" + scene_name + "_depth_jump_runs", c[2]);
          }
          char b[256];
          std::snprintf(
              b, sizeof b, "| %s | %d | %.1f %% | %.0f | %.2f | %.2f | %.2f | %d (%.0f %% ok) |\n",
              p.c_str(), s.runs, s.runs ? 100.0 * s.success / s.runs : 0.0, median(s.iterations),
              median(s.final_error_px), percentile(s.final_error_px, 0.99), median(s.device_time_s),
              s.jump_runs, s.jump_runs ? 100.0 * s.jump_success / s.jump_runs : 0.0);
          text << b;
          std::snprintf(b, sizeof b,
                        "|   %s: %d converged within tolerance (truth), %d of %d unreachable "
                        "destinations correctly refused, %d ended on their best reachable count "
                        "pair |\n",
                        p.c_str(), s.converged_ok, s.correct_refusals, s.unreachable, s.best_pair);
          refusals << b;
        };
        text << "Laser pointing on the simulated corridor and lab (f = " << o->focal_px
             << " px; truth final error)\n\n| method | runs | success | median iterations | median "
                "error px | "
                "p99 error px | median device time s | depth jumps "
                "|\n|---|---|---|---|---|---|---|---|\n";
        report("ours", ours);
        report("paper", paper);
        text << "\nSuccess = converged within tolerance + 0.5 px of the destination (truth), or a "
                "refusal where the truth confirms that no PTU count pair puts a visible spot "
                "there:\n\n"
             << refusals.str();
        r.target("ours_success_rate", ">= 0.99");
        r.target("ours_median_iterations", "<= 3");
        r.target("ours_p99_final_error_px", "<= 1");
        r.details["runs"] = runs;
        r.details["calibration"] = "scene rig (dev only)";
        r.text = text.str();
        return r.print(ctx);
      };
    });

}  // namespace
#endif
