// ldv-bench sim-focus: the simulated LDV's built-in autofocus against the paper's Table 2 (retro
// tape at 10-140 m in assets/scenes/lab.json), the untreated surfaces of the 30 m corridor
// (Table 4's 11-21) and the renderer's speed. The autofocus runs through the device interface
// only (start, poll, read back); the benchmark reads the simulator's truth for the true distance
// and best step.
#if __has_include("ldv/sim/sim_ldv.h") && __has_include("ldv/sim/sim_devices.h")
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <sstream>
#include <vector>

#include "cli/registry.h"
#include "ldv/geometry/pointing.h"
#include "ldv/sim/render.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/sim_ldv.h"
#include "ldv/sim/world.h"

namespace {

struct Options {
  std::uint64_t seed = 1;
  std::string lab = "lab";
  std::string corridor = "corridor";
  double poll_period_s = 0.25;  // how often the host asks for the autofocus result
  int points_per_surface = 10;
  int render_frames = 40;
};

// Table 2 as printed (built-in focus on retro tape).
struct Table2Row {
  double distance_m;
  int level;
  int step;
  int ours_level;
  int ours_step;
  int search_range;
};
constexpr Table2Row kTable2[] = {
    {10, 512, 2581, 512, 2578, 20},  {20, 512, 2769, 512, 2768, 19},
    {30, 512, 2837, 512, 2838, 18},  {40, 512, 2886, 512, 2889, 18},
    {60, 489, 2912, 492, 2913, 18},  {80, 463, 2931, 461, 2931, 18},
    {120, 410, 2939, 407, 2938, 18}, {140, 377, 2957, 381, 2958, 18},
};

Eigen::Vector3d surface_centre(const ldv::sim::SurfaceSpec& s) {
  if (s.shape == ldv::sim::ShapeKind::box) return s.box_center_world;
  return s.corner_world + 0.5 * (s.edge_u_world + s.edge_v_world);
}

struct AutofocusRun {
  bool ok = false;
  int step = 0;
  int level = 0;
  double device_time_s = 0;
  std::uint64_t commands = 0;
};

// The host side of the built-in autofocus: start a full search, poll until found, read back.
AutofocusRun run_builtin_autofocus(ldv::DeviceSet& d, double poll_period_s) {
  AutofocusRun r;
  const std::uint64_t c0 = d.ldv->commands_sent();
  const double t0 = d.clock->now_s();
  if (!d.ldv->start_autofocus(ldv::AutofocusSpan::full).ok()) return r;
  for (int i = 0; i < 2000; ++i) {
    auto st = d.ldv->autofocus_status();
    if (!st.ok()) return r;
    if (st->state == ldv::AutofocusState::found) {
      r.ok = true;
      break;
    }
    if (st->state == ldv::AutofocusState::failed) break;
    d.clock->sleep_for(poll_period_s);
  }
  r.device_time_s = d.clock->now_s() - t0;
  auto step = d.ldv->focus_step();
  auto level = d.ldv->signal_level();
  r.step = step.ok() ? *step : -1;
  r.level = level.ok() ? *level : -1;
  r.commands = d.ldv->commands_sent() - c0;
  return r;
}

bool aim(ldv::DeviceSet& d, const ldv::sim::World& w, const Eigen::Vector3d& target_world,
         ldv::geom::PanTilt* out) {
  const Eigen::Vector3d in_ldv = w.world_from_ldv().inverse() * target_world;
  const auto sol = ldv::geom::point_beam_at(w.rig_extrinsics(), in_ldv);
  if (!sol) return false;
  if (!d.ptu->move_to(sol->ptu.pan_rad, sol->ptu.tilt_rad).ok()) return false;
  if (!d.ptu->await_motion(30.0).ok()) return false;
  *out = sol->ptu;
  return true;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

LDV_REGISTER_COMMAND(
    bench, "sim-focus",
    "Simulated LDV: built-in autofocus vs Table 2, untreated levels at 30 m, render speed",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--seed", o->seed, "Simulator seed");
      sub.add_option("--lab", o->lab, "Scene with the Table 2 retro targets");
      sub.add_option("--corridor", o->corridor, "Scene with the 30 m corridor");
      sub.add_option("--poll-s", o->poll_period_s, "Autofocus polling period")
          ->check(CLI::PositiveNumber);
      sub.add_option("--points", o->points_per_surface, "Spots per untreated surface")
          ->check(CLI::PositiveNumber);
      sub.add_option("--render-frames", o->render_frames, "Frames for the render speed")
          ->check(CLI::NonNegativeNumber);
      return [o](const ldv::cli::Context& ctx) {
        using namespace ldv::sim;
        ldv::cli::BenchReport r;
        r.bench = "sim-focus";
        std::ostringstream text;

        // ---- Table 2: retro tape on the lab range -------------------------------------------
        std::shared_ptr<World> lab;
        auto clock = ldv::make_clock(true);
        ldv::DeviceSet d = make_sim_devices_from_scene(scene_path(o->lab), clock, o->seed, &lab);
        if (!d.complete()) {
          std::fprintf(stderr, "sim-focus: simulated device set incomplete\n");
          return 1;
        }
        nlohmann::json rows = nlohmann::json::array();
        double max_step_err = 0, max_level_err_pct = 0, min_t = 1e9, max_t = 0;
        int found_rows = 0;
        text << "Table 2 (retro tape; level 0..512; step 0..3300), simulated built-in focus\n\n";
        text
            << "| D (m) | true D (m) | paper level | paper step | sim level | sim step | true best "
               "| step err | level err % | device time (s) | commands |\n";
        text << "|---|---|---|---|---|---|---|---|---|---|---|\n";
        for (const Table2Row& row : kTable2) {
          // The retro target nearest to the row's distance.
          const SurfaceSpec* target = nullptr;
          double best_gap = 1e9;
          ldv::geom::PanTilt angles;
          for (const SurfaceSpec& s : lab->scene().surfaces) {
            if (!s.optics.retro_reflective) continue;
            const double dist = (surface_centre(s) - lab->world_from_ldv().translation).norm();
            if (std::abs(dist - row.distance_m) < best_gap) {
              best_gap = std::abs(dist - row.distance_m);
              target = &s;
            }
          }
          if (!target || best_gap > 0.1 * row.distance_m) {
            text << "| " << row.distance_m << " | no retro target in " << o->lab << " |\n";
            max_step_err = 1e9;
            continue;
          }
          if (!aim(d, *lab, surface_centre(*target), &angles)) {
            text << "| " << row.distance_m << " | cannot point at " << target->name << " |\n";
            max_step_err = 1e9;
            continue;
          }
          const auto truth = ldv_truth(*d.ldv);
          const AutofocusRun af = run_builtin_autofocus(d, o->poll_period_s);
          const bool on_target = truth && truth->hit.hit && truth->hit.surface_id == target->id;
          const double step_err = std::abs(af.step - row.step);
          const double level_err = 100.0 * std::abs(af.level - row.level) / row.level;
          if (af.ok && on_target) {
            ++found_rows;
            max_step_err = std::max(max_step_err, step_err);
            max_level_err_pct = std::max(max_level_err_pct, level_err);
          } else {
            max_step_err = 1e9;
            max_level_err_pct = 1e9;
          }
          min_t = std::min(min_t, af.device_time_s);
          max_t = std::max(max_t, af.device_time_s);
          const double true_d = truth ? truth->distance_m : 0.0;
          const double true_best = truth ? truth->best_focus_step : 0.0;
          text << "| " << row.distance_m << " | " << fmt("%.2f", true_d) << " | " << row.level
               << " | " << row.step << " | " << af.level << " | " << af.step << " | "
               << fmt("%.0f", true_best) << " | " << fmt("%.0f", step_err) << " | "
               << fmt("%.1f", level_err) << " | " << fmt("%.2f", af.device_time_s) << " | "
               << af.commands << (on_target ? "" : " (beam not on the tape)") << " |\n";
          rows.push_back({{"distance_m", row.distance_m},
                          {"true_distance_m", true_d},
                          {"target", target->name},
                          {"on_target", on_target},
                          {"found", af.ok},
                          {"paper_level", row.level},
                          {"paper_step", row.step},
                          {"sim_level", af.level},
                          {"sim_step", af.step},
                          {"true_best_step", true_best},
                          {"step_error", step_err},
                          {"level_error_pct", level_err},
                          {"device_time_s", af.device_time_s},
                          {"commands", af.commands}});
        }
        r.details["table2"] = rows;

        // ---- Table 4: untreated corridor surfaces at about 30 m ------------------------------
        std::shared_ptr<World> corridor;
        auto clock2 = ldv::make_clock(true);
        ldv::DeviceSet c =
            make_sim_devices_from_scene(scene_path(o->corridor), clock2, o->seed, &corridor);
        nlohmann::json surf = nlohmann::json::array();
        double min_level = 1e9, max_level = -1;
        int occluded = 0;
        text << "\nUntreated corridor surfaces at 22-35 m: built-in focus at up to "
             << o->points_per_surface
             << " random spots each (mean level)\n\n| surface | distance (m) | levels | mean |\n"
                "|---|---|---|---|\n";
        for (const SurfaceSpec& s : corridor->scene().surfaces) {
          if (s.optics.retro_reflective) continue;
          // Random spots over the whole surface (seeded), kept if the beam lands on s itself at
          // 22-35 m facing it within 60 degrees. A spot where a person walked through the beam
          // during the 15 s sweep is not a reading of the surface: it is counted and dropped
          // (session 1's 0 on the chalkboard stand was the person, not the surface).
          std::vector<int> levels;
          double dist = 0;
          std::mt19937 rng(static_cast<unsigned>(o->seed * 1000 + s.id));
          std::uniform_real_distribution<double> u01(0.03, 0.97), pm1(-0.97, 0.97);
          for (int tries = 0; tries < 60 && int(levels.size()) < o->points_per_surface; ++tries) {
            Eigen::Vector3d p;
            if (s.shape == ShapeKind::quad) {
              p = s.corner_world + u01(rng) * s.edge_u_world + u01(rng) * s.edge_v_world;
            } else {
              const Eigen::Vector3d h = s.box_half_extents_m;
              p = s.box_center_world + s.box_rotation * Eigen::Vector3d(pm1(rng) * h.x(),
                                                                        pm1(rng) * h.y(),
                                                                        pm1(rng) * h.z());
            }
            ldv::geom::PanTilt angles;
            if (!aim(c, *corridor, p, &angles)) continue;
            const auto t = ldv_truth(*c.ldv);
            if (!t || !t->hit.hit || t->hit.surface_id != s.id) continue;
            if (t->distance_m < 22.0 || t->distance_m > 35.0 || t->hit.incidence_cos < 0.5)
              continue;
            const double t0 = clock2->now_s();
            const AutofocusRun af = run_builtin_autofocus(c, o->poll_period_s);
            if (!af.ok) continue;
            const auto pos = corridor->beam_state_at(clock2->now_s()).ptu;
            bool person = false;
            for (double tt = t0; tt <= clock2->now_s() + 1e-9 && !person; tt += 0.05)
              person = corridor->trace_beam(pos.pan_rad, pos.tilt_rad, tt).person_id >= 0;
            if (person) {
              ++occluded;
              continue;
            }
            levels.push_back(af.level);
            dist = t->distance_m;
          }
          if (levels.empty()) continue;
          double mean = 0;
          for (int l : levels) mean += double(l) / levels.size();
          min_level = std::min(min_level, mean);
          max_level = std::max(max_level, mean);
          std::ostringstream lv;
          for (std::size_t i = 0; i < levels.size(); ++i) lv << (i ? " " : "") << levels[i];
          text << "| " << s.name << " | " << fmt("%.2f", dist) << " | " << lv.str() << " | "
               << fmt("%.1f", mean) << " |\n";
          surf.push_back({{"surface", s.name},
                          {"distance_m", dist},
                          {"levels", levels},
                          {"mean_level", mean},
                          {"q_times_distance_m", s.optics.return_q_times_distance_m}});
        }
        r.details["untreated_30m"] = surf;
        text << "(Table 4 prints 11-21 for these surfaces at 23-31 m.) " << occluded
             << " spots dropped: the person walked through the beam during the sweep.\n";
        r.details["spots_occluded_by_person"] = occluded;

        // ---- render speed -----------------------------------------------------------------
        double fps = 0;
        double fps_moving = 0;  // every frame re-cast: the camera turns a little each frame
        if (o->render_frames > 0) {
          fps = measure_render_fps(corridor, o->render_frames);
          fps_moving = measure_render_fps(corridor, o->render_frames, true);
        }

        r.metric("max_step_error_vs_table2", max_step_err);
        r.metric("max_level_error_pct_vs_table2", max_level_err_pct);
        r.metric("min_autofocus_device_time_s", found_rows ? min_t : 0.0);
        r.metric("max_autofocus_device_time_s", found_rows ? max_t : 0.0);
        r.metric("min_untreated_level_30m", surf.empty() ? 0.0 : min_level);
        r.metric("max_untreated_level_30m", surf.empty() ? 0.0 : max_level);
        r.metric("render_fps_640x480", fps);
        r.metric("render_fps_640x480_moving_camera", fps_moving);
        r.target("max_step_error_vs_table2", "<= 25");
        r.target("max_level_error_pct_vs_table2", "<= 5");
        r.target("min_autofocus_device_time_s", ">= 14");
        r.target("max_autofocus_device_time_s", "<= 16");
        r.target("min_untreated_level_30m", ">= 10");
        r.target("max_untreated_level_30m", "<= 25");
        r.target("render_fps_640x480", ">= 20");
        r.target("render_fps_640x480_moving_camera", ">= 20");
        r.details["seed"] = o->seed;
        r.details["poll_period_s"] = o->poll_period_s;
        r.text = text.str();
        return r.print(ctx);
      };
    });

}  // namespace
#endif
