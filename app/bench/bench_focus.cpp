// ldv-bench focus: the three focus strategies (the device's own full-range autofocus, the paper's
// multi-scale search, ours) on the simulated LDV, on retro tape at the Table 2 distances
// (assets/scenes/lab.json) and on random untreated surfaces of the corridor and lab scenes. The
// benchmark aims the beam with the simulator's true rig (pointing is benchmarked separately), gives
// each strategy the true distance plus a Gaussian error with the eq. 9 sigma (what triangulation
// would give), and compares the result with a full sweep of the true level (truth API, no read
// noise): level ratio and step error. Device time and LDV commands are what the strategies spent.
#if __has_include("ldv/sim/sim_ldv.h") && __has_include("ldv/control/focus.h")
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <sstream>
#include <vector>

#include "cli/registry.h"
#include "ldv/control/focus.h"
#include "ldv/geometry/depth_error.h"
#include "ldv/geometry/pointing.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/sim_ldv.h"
#include "ldv/sim/world.h"

namespace {

using namespace ldv;

struct Options {
  std::uint64_t seed = 1;
  int random_surfaces = 50;
  int start_step = 1500;  // focus motor position before each run
};

struct Table2Row {
  double distance_m;
  int level, step, ours_level, ours_step, range;
};
constexpr Table2Row kTable2[] = {
    {10, 512, 2581, 512, 2578, 20},  {20, 512, 2769, 512, 2768, 19},
    {30, 512, 2837, 512, 2838, 18},  {40, 512, 2886, 512, 2889, 18},
    {60, 489, 2912, 492, 2913, 18},  {80, 463, 2931, 461, 2931, 18},
    {120, 410, 2939, 407, 2938, 18}, {140, 377, 2957, 381, 2958, 18},
};

Eigen::Vector3d centre(const sim::SurfaceSpec& s) {
  if (s.shape == sim::ShapeKind::box) return s.box_center_world;
  return s.corner_world + 0.5 * (s.edge_u_world + s.edge_v_world);
}

bool aim(DeviceSet& d, const sim::World& w, const Eigen::Vector3d& target_world) {
  const auto sol =
      geom::point_beam_at(w.rig_extrinsics(), w.world_from_ldv().inverse() * target_world);
  if (!sol) return false;
  return d.ptu->move_to(sol->ptu.pan_rad, sol->ptu.tilt_rad).ok() && d.ptu->await_motion(30.0).ok();
}

struct SweepBest {
  int step = 0;
  double level = 0;
};

// Full sweep of the true level at the current spot (truth, no read noise).
SweepBest full_sweep(const sim::World& w, const Vibrometer& ldv, double time_s) {
  const auto params = sim::ldv_model_params(ldv).value_or(sim::LevelModelParams{});
  const auto pos = w.beam_state_at(time_s).ptu;
  SweepBest b;
  int first = 0, last = 0;
  for (int s = sim::kLdvMinStep; s <= sim::kLdvMaxStep; ++s) {
    const double l =
        sim::ldv_truth_for(w, params, w.seed(), pos.pan_rad, pos.tilt_rad, s, time_s).true_level;
    if (l > b.level + 1e-9) {
      b.level = l;
      first = last = s;
    } else if (std::abs(l - b.level) <= 1e-9 && last == s - 1) {
      last = s;
    }
  }
  b.step = (first + last) / 2;
  return b;
}

struct Case {
  std::string scene, label;
  double true_distance_m = 0;
  bool retro = false;
  Eigen::Vector3d target_world;
  int paper_row = -1;
};

struct Run {
  int step = 0, level = 0;
  double true_level = 0, device_time_s = 0, level_ratio = 0;
  int step_error = 0;
  std::uint64_t commands = 0;
  bool ok = false;
  std::string path;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

LDV_REGISTER_COMMAND(
    bench, "focus", "Table 2: built-in vs paper's multi-scale vs our fast focus on the simulator",
    [](CLI::App& sub) -> cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--seed", o->seed, "Simulator and case seed");
      sub.add_option("--random-surfaces", o->random_surfaces, "Untreated surface cases")
          ->check(CLI::NonNegativeNumber);
      return [o](const cli::Context& ctx) {
        cli::BenchReport r;
        r.bench = "focus";
        std::ostringstream text;
        std::mt19937 rng(static_cast<unsigned>(o->seed));
        const char* names[3] = {"builtin", "paper", "fast"};
        std::vector<double> times[3], ratios[3], step_errs[3];
        std::vector<double> commands[3];
        nlohmann::json cases = nlohmann::json::array();
        std::vector<std::array<Run, 3>> table2_runs(8);
        std::vector<bool> table2_done(8, false);
        std::vector<int> table2_best(8, 0);
        std::vector<double> table2_dist(8, 0);

        for (const std::string scene_name : {"lab", "corridor"}) {
          std::shared_ptr<sim::World> world;
          auto clock = make_clock(true);
          DeviceSet d =
              sim::make_sim_devices_from_scene(sim::scene_path(scene_name), clock, o->seed, &world);
          if (!d.complete()) {
            std::fprintf(stderr, "focus: simulated devices incomplete for %s\n",
                         scene_name.c_str());
            return 1;
          }
          const auto fr = d.ldv->focus_range();
          const auto fs = d.ldv->signal_level_full_scale();
          std::vector<Case> list;
          if (scene_name == "lab") {
            for (int i = 0; i < 8; ++i) {
              const sim::SurfaceSpec* best = nullptr;
              double gap = 1e9;
              for (const auto& s : world->scene().surfaces) {
                if (!s.optics.retro_reflective) continue;
                const double dist = (centre(s) - world->world_from_ldv().translation).norm();
                if (std::abs(dist - kTable2[i].distance_m) < gap)
                  gap = std::abs(dist - kTable2[i].distance_m), best = &s;
              }
              if (best && gap < 0.1 * kTable2[i].distance_m)
                list.push_back({scene_name, best->name, 0, true, centre(*best), i});
            }
          }
          // Random untreated surface points (half the cases from each scene).
          const int want = scene_name == "lab" ? o->random_surfaces / 2
                                               : o->random_surfaces - o->random_surfaces / 2;
          std::vector<const sim::SurfaceSpec*> untreated;
          for (const auto& s : world->scene().surfaces)
            if (!s.optics.retro_reflective && s.shape == sim::ShapeKind::quad)
              untreated.push_back(&s);
          std::uniform_real_distribution<double> u01(0.05, 0.95);
          int added = 0;
          for (int tries = 0; added < want && tries < 2000 && !untreated.empty(); ++tries) {
            const auto* s =
                untreated[std::uniform_int_distribution<std::size_t>(0, untreated.size() - 1)(rng)];
            const Eigen::Vector3d p =
                s->corner_world + u01(rng) * s->edge_u_world + u01(rng) * s->edge_v_world;
            const double dist = (p - world->world_from_ldv().translation).norm();
            if (dist < 4.0 || dist > 60.0) continue;
            list.push_back({scene_name, s->name, 0, false, p, -1});
            ++added;
          }

          for (Case& c : list) {
            if (!aim(d, *world, c.target_world)) continue;
            const auto truth = sim::ldv_truth(*d.ldv);
            if (!truth || !truth->hit.hit || truth->hit.person_id >= 0) continue;
            if (!c.retro && (!truth->hit.surface || truth->hit.surface->name != c.label)) continue;
            c.true_distance_m = truth->distance_m;
            const SweepBest sweep = full_sweep(*world, *d.ldv, clock->now_s());
            // The distance the engine would have: eq. 9's error at a mid zoom (f = 6456 px, the
            // paper's plane test), 0.5 px spot error, PTU resolution, B = 1 m.
            geom::DepthErrorModel em;
            em.pixel_error_px = 0.5;
            em.focal_px = 6456;
            em.ptu_resolution_rad = geom::deg_to_rad(0.012857);
            const double sigma = em.absolute_error_m(c.true_distance_m);
            const double measured =
                c.true_distance_m + std::normal_distribution<double>(0, sigma)(rng);
            std::array<Run, 3> runs;
            for (int k = 0; k < 3; ++k) {
              if (!d.ldv->set_focus_step(o->start_step).ok()) continue;
              auto focuser = k == 0   ? control::make_builtin_focuser()
                             : k == 1 ? control::make_paper_focuser()
                                      : control::make_fast_focuser();
              control::FocusRequest req;
              req.distance_m = measured;
              req.distance_error_m = sigma;
              if (fr) req.range = *fr;
              if (fs) req.full_scale = *fs;
              const auto out = focuser->focus(*d.ldv, *clock, req);
              const auto after = sim::ldv_truth(*d.ldv);
              Run& run = runs[k];
              run.ok = out.status.ok();
              run.step = out.step;
              run.level = out.level;
              run.true_level = after ? after->true_level : 0;
              run.device_time_s = out.device_time_s;
              run.commands = out.commands;
              run.level_ratio = sweep.level > 0 ? run.true_level / sweep.level : 0;
              run.step_error = std::abs(out.step - sweep.step);
              run.path = out.path;
              times[k].push_back(run.device_time_s);
              ratios[k].push_back(run.level_ratio);
              step_errs[k].push_back(run.step_error);
              commands[k].push_back(double(run.commands));
            }
            nlohmann::json jc{{"scene", c.scene},
                              {"surface", c.label},
                              {"retro", c.retro},
                              {"true_distance_m", c.true_distance_m},
                              {"measured_distance_m", measured},
                              {"sweep_best_step", sweep.step},
                              {"sweep_best_level", sweep.level},
                              {"true_best_step", truth->best_focus_step}};
            for (int k = 0; k < 3; ++k)
              jc[names[k]] = {{"step", runs[k].step},
                              {"level", runs[k].level},
                              {"true_level", runs[k].true_level},
                              {"level_ratio", runs[k].level_ratio},
                              {"step_error", runs[k].step_error},
                              {"device_time_s", runs[k].device_time_s},
                              {"commands", runs[k].commands},
                              {"ok", runs[k].ok},
                              {"path", runs[k].path}};
            cases.push_back(jc);
            if (c.paper_row >= 0) {
              table2_runs[c.paper_row] = runs;
              table2_done[c.paper_row] = true;
              table2_best[c.paper_row] = sweep.step;
              table2_dist[c.paper_row] = c.true_distance_m;
            }
          }
        }

        text
            << "Table 2 (retro tape; level 0..512; step 0..3300): paper as printed | simulated\n\n";
        text << "| D (m) | paper built-in level/step | paper ours level/step | paper range | sim "
                "built-in level/step/time | sim paper level/step/time | sim fast level/step/time | "
                "sweep best step |\n|---|---|---|---|---|---|---|---|\n";
        for (int i = 0; i < 8; ++i) {
          const auto& p = kTable2[i];
          text << "| " << p.distance_m << " | " << p.level << " / " << p.step << " | "
               << p.ours_level << " / " << p.ours_step << " | " << p.range << " | ";
          if (!table2_done[i]) {
            text << "no target | | | |\n";
            continue;
          }
          for (int k = 0; k < 3; ++k) {
            const Run& x = table2_runs[i][k];
            text << x.level << " / " << x.step << " / " << fmt("%.2f s", x.device_time_s) << " | ";
          }
          text << table2_best[i] << " |\n";
        }
        text << "\nAll " << times[2].size()
             << " cases (Table 2 tape + random untreated surfaces):\n\n"
             << "| strategy | median time (s) | max time (s) | median commands | min level ratio | "
                "max step error |\n|---|---|---|---|---|---|\n";
        for (int k = 0; k < 3; ++k) {
          const double tmax =
              times[k].empty() ? 0 : *std::max_element(times[k].begin(), times[k].end());
          const double rmin =
              ratios[k].empty() ? 0 : *std::min_element(ratios[k].begin(), ratios[k].end());
          const double emax = step_errs[k].empty()
                                  ? 0
                                  : *std::max_element(step_errs[k].begin(), step_errs[k].end());
          text << "| " << names[k] << " | " << fmt("%.3f", median(times[k])) << " | "
               << fmt("%.3f", tmax) << " | " << fmt("%.0f", median(commands[k])) << " | "
               << fmt("%.3f", rmin) << " | " << fmt("%.0f", emax) << " |\n";
          r.metric(std::string(names[k]) + "_median_device_time_s", median(times[k]));
          r.metric(std::string(names[k]) + "_median_commands", median(commands[k]));
          r.metric(std::string(names[k]) + "_min_level_ratio", rmin);
          r.metric(std::string(names[k]) + "_max_step_error", emax);
        }
        int fast_misses = 0;
        for (std::size_t i = 0; i < ratios[2].size(); ++i)
          fast_misses += ratios[2][i] < 0.98 || step_errs[2][i] > 3;
        r.metric("fast_cases_missing_targets", fast_misses);
        r.metric("cases", double(times[2].size()));
        r.target("fast_median_device_time_s", "<= 0.3");
        r.target("paper_median_device_time_s", "~1.0");
        r.target("fast_min_level_ratio", ">= 0.98");
        r.target("fast_max_step_error", "<= 3");
        r.details["cases"] = cases;
        r.text = text.str();
        return r.print(ctx);
      };
    });

}  // namespace
#endif
