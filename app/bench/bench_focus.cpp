// ldv-bench focus: the three focus strategies (the device's own full-range autofocus, the paper's
// multi-scale search, ours) on the simulated LDV, on retro tape at the Table 2 distances
// (assets/scenes/lab.json) and on random untreated surfaces of the lab and corridor scenes.
//
// What each strategy is given, as the engine would have it:
// - a calibrated eq. 13: before the cases, the device's own autofocus runs on the lab's retro
//   tapes (10-140 m) and on the whiteboard (5.7 m), and eq. 13 is fitted to (triangulated
//   distance, best step) as the calibration's focus-curve step does; its residuals at those
//   distances form the residual table that only our strategy uses (NOTES 4);
// - the true distance plus a Gaussian error with the eq. 9 sigma (what triangulation would give);
// - the motor where the pointing left it: eq. 13's step for that distance (the engine pre-focuses
//   the beam for the spot detection while it points).
// The beam is aimed with the simulator's true rig (pointing is benchmarked separately). The scenes
// are loaded without their people: a person walking through the beam during the 15 s sweep would
// change what is being focused on, which is the mission benchmark's business, not this one's.
// Untreated cases are surfaces with a usable return, as the paper focuses only on those: the hit
// faces the beam within 60 degrees and the full sweep's best true level is at least
// --min-level counts (grazing walls and floors return almost nothing: a Lambertian return falls
// like the cosine of the incidence, and they read 0-3 of 512 at 20-30 m).
// Each result is compared with a full sweep of the true level at the same spot (truth API, the
// vibrometer's own seed, no read noise): level ratio and step error.
#if __has_include("ldv/sim/sim_ldv.h") && __has_include("ldv/control/focus.h") && \
                                                        __has_include("ldv/calib/focus_fit.h")
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <sstream>
#include <vector>

#include "cli/registry.h"
#include "ldv/calib/focus_fit.h"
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
  double min_level = 5.0;  // usable return: the full sweep's best true level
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
constexpr const char* kNames[3] = {"builtin", "paper", "fast"};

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

// Full sweep of the true level at the current spot (truth, the vibrometer's own seed, no read
// noise); a plateau of equal maxima (saturated tape) gives its middle.
SweepBest full_sweep(const Vibrometer& ldv) {
  SweepBest b;
  int first = 0, last = 0;
  for (int s = sim::kLdvMinStep; s <= sim::kLdvMaxStep; ++s) {
    const auto t = sim::ldv_truth_at_step(ldv, s);
    const double l = t ? t->true_level : 0.0;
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

// The distance the engine would have: eq. 9's error at a mid zoom (f = 6456 px, the paper's
// plane test), 0.5 px spot error, PTU resolution, B = 1 m.
double distance_sigma_m(double distance_m) {
  geom::DepthErrorModel em;
  em.pixel_error_px = 0.5;
  em.focal_px = 6456;
  em.ptu_resolution_rad = geom::deg_to_rad(0.012857);
  return em.absolute_error_m(distance_m);
}

struct Case {
  std::string scene, label;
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

struct Bench {
  std::shared_ptr<sim::World> world;
  std::shared_ptr<Clock> clock;
  DeviceSet d;
};

Bench make_bench(const std::string& scene_name, std::uint64_t seed) {
  Bench b;
  sim::Scene scene = sim::load_scene(sim::scene_path(scene_name));
  scene.people.clear();  // see the header comment
  b.world = std::make_shared<sim::World>(std::move(scene), seed);
  b.clock = make_clock(true);
  b.d = sim::make_sim_devices(b.world, b.clock, seed);
  return b;
}

const sim::SurfaceSpec* retro_near(const sim::World& w, double distance_m) {
  const sim::SurfaceSpec* best = nullptr;
  double gap = 1e9;
  for (const auto& s : w.scene().surfaces) {
    if (!s.optics.retro_reflective) continue;
    const double dist = (centre(s) - w.world_from_ldv().translation).norm();
    if (std::abs(dist - distance_m) < gap) gap = std::abs(dist - distance_m), best = &s;
  }
  return best && gap < 0.1 * distance_m ? best : nullptr;
}

// The calibration's focus-curve step: the device's own autofocus on targets at known distances
// (triangulated: truth plus the eq. 9 error), eq. 13 fitted to them, residuals kept.
struct Calibration {
  geom::FocusLaw law;
  control::FocusResidualTable residuals;
  nlohmann::json points = nlohmann::json::array();
  double rms_steps = 0;
};

Calibration calibrate(std::uint64_t seed, std::mt19937& rng) {
  Calibration c;
  Bench b = make_bench("lab", seed + 1000);  // its own speckle realisation
  std::vector<Eigen::Vector3d> targets;
  for (const auto& row : kTable2)
    if (const auto* s = retro_near(*b.world, row.distance_m)) targets.push_back(centre(*s));
  for (const auto& s : b.world->scene().surfaces)
    if (s.name.rfind("whiteboard (", 0) == 0) targets.push_back(centre(s));
  std::vector<calib::FocusSample> samples;
  auto builtin = control::make_builtin_focuser();
  for (const auto& p : targets) {
    if (!aim(b.d, *b.world, p)) continue;
    const auto truth = sim::ldv_truth(*b.d.ldv);
    if (!truth || !truth->hit.hit) continue;
    const double sigma = distance_sigma_m(truth->distance_m);
    const double measured = truth->distance_m + std::normal_distribution<double>(0, sigma)(rng);
    const auto out = builtin->focus(*b.d.ldv, *b.clock, control::FocusRequest{});
    if (!out.status.ok()) continue;
    samples.push_back({measured, double(out.step)});
  }
  const auto fit = calib::fit_focus_law(samples);
  if (fit.ok()) c.law = fit.law;
  c.rms_steps = fit.rms_steps;
  for (const auto& s : samples) {
    const double r = s.best_step - c.law.step_for_distance(s.distance_m);
    c.residuals.add(s.distance_m, r);
    c.points.push_back({{"distance_m", s.distance_m}, {"step", s.best_step}, {"residual", r}});
  }
  return c;
}

// Random untreated spots with a usable return (see the header comment).
std::vector<Case> untreated_cases(Bench& b, const std::string& scene_name, int want,
                                  double min_level, std::mt19937& rng, int* rejected) {
  std::vector<const sim::SurfaceSpec*> untreated;
  for (const auto& s : b.world->scene().surfaces)
    if (!s.optics.retro_reflective) untreated.push_back(&s);
  std::vector<Case> list;
  std::uniform_real_distribution<double> u01(0.02, 0.98), pm1(-0.98, 0.98);
  for (int tries = 0; int(list.size()) < want && tries < 4000 && !untreated.empty(); ++tries) {
    const auto* s =
        untreated[std::uniform_int_distribution<std::size_t>(0, untreated.size() - 1)(rng)];
    Eigen::Vector3d p;
    if (s->shape == sim::ShapeKind::quad) {
      p = s->corner_world + u01(rng) * s->edge_u_world + u01(rng) * s->edge_v_world;
    } else {
      const Eigen::Vector3d h = s->box_half_extents_m;
      p = s->box_center_world +
          s->box_rotation * Eigen::Vector3d(pm1(rng) * h.x(), pm1(rng) * h.y(), pm1(rng) * h.z());
    }
    const double dist = (p - b.world->world_from_ldv().translation).norm();
    if (dist < 4.0 || dist > 60.0) continue;
    if (!aim(b.d, *b.world, p)) continue;
    const auto t = sim::ldv_truth(*b.d.ldv);
    if (!t || !t->hit.hit || !t->hit.surface || t->hit.optics.retro_reflective) continue;
    if (t->distance_m < 4.0 || std::abs(t->hit.incidence_cos) < 0.5) {
      ++*rejected;
      continue;
    }
    if (full_sweep(*b.d.ldv).level < min_level) {
      ++*rejected;
      continue;
    }
    list.push_back({scene_name, t->hit.surface->name, false, p, -1});
  }
  return list;
}

LDV_REGISTER_COMMAND(
    bench, "focus", "Table 2: built-in vs paper's multi-scale vs our fast focus on the simulator",
    [](CLI::App& sub) -> cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--seed", o->seed, "Simulator and case seed");
      sub.add_option("--random-surfaces", o->random_surfaces, "Untreated surface cases")
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--min-level", o->min_level,
                     "Usable return: least full-sweep best level of an untreated case");
      return [o](const cli::Context& ctx) {
        cli::BenchReport r;
        r.bench = "focus";
        std::ostringstream text;
        std::mt19937 rng(static_cast<unsigned>(o->seed));
        std::vector<double> times[3], ratios[3], step_errs[3], commands[3];
        nlohmann::json cases = nlohmann::json::array();
        std::array<std::array<Run, 3>, 8> table2_runs{};
        std::array<bool, 8> table2_done{};
        std::array<int, 8> table2_best{};
        std::array<double, 8> table2_level{};
        int rejected = 0;

        const Calibration cal = calibrate(o->seed, rng);
        r.details["calibration"] = {{"a", cal.law.a},
                                    {"b", cal.law.b},
                                    {"rms_steps", cal.rms_steps},
                                    {"points", cal.points}};

        for (const std::string scene_name : {"lab", "corridor"}) {
          Bench b = make_bench(scene_name, o->seed);
          if (!b.d.complete()) {
            std::fprintf(stderr, "focus: simulated devices incomplete for %s\n",
                         scene_name.c_str());
            return 1;
          }
          const auto fr = b.d.ldv->focus_range();
          const auto fs = b.d.ldv->signal_level_full_scale();
          std::vector<Case> list;
          if (scene_name == "lab") {
            for (int i = 0; i < 8; ++i)
              if (const auto* s = retro_near(*b.world, kTable2[i].distance_m))
                list.push_back({scene_name, s->name, true, centre(*s), i});
          }
          const int want = scene_name == "lab" ? o->random_surfaces / 2
                                               : o->random_surfaces - o->random_surfaces / 2;
          for (Case& c : untreated_cases(b, scene_name, want, o->min_level, rng, &rejected))
            list.push_back(c);

          for (const Case& c : list) {
            if (!aim(b.d, *b.world, c.target_world)) continue;
            const auto truth = sim::ldv_truth(*b.d.ldv);
            if (!truth || !truth->hit.hit || truth->hit.person_id >= 0) continue;
            const SweepBest sweep = full_sweep(*b.d.ldv);
            const double sigma = distance_sigma_m(truth->distance_m);
            const double measured =
                truth->distance_m + std::normal_distribution<double>(0, sigma)(rng);
            const int start_step = cal.law.clamp_step(cal.law.step_for_distance(measured));
            std::array<Run, 3> runs;
            std::vector<control::FocusSample> fast_samples;
            for (int k = 0; k < 3; ++k) {
              if (!b.d.ldv->set_focus_step(start_step).ok()) continue;
              auto focuser = k == 0   ? control::make_builtin_focuser()
                             : k == 1 ? control::make_paper_focuser()
                                      : control::make_fast_focuser();
              control::FocusRequest req;
              req.distance_m = measured;
              req.distance_error_m = sigma;
              req.law = cal.law;
              req.residuals = &cal.residuals;
              if (fr) req.range = *fr;
              if (fs) req.full_scale = *fs;
              const auto out = focuser->focus(*b.d.ldv, *b.clock, req);
              const auto after = sim::ldv_truth(*b.d.ldv);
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
              if (k == 2) fast_samples = out.samples;
              times[k].push_back(run.device_time_s);
              ratios[k].push_back(run.level_ratio);
              step_errs[k].push_back(run.step_error);
              commands[k].push_back(double(run.commands));
            }
            nlohmann::json jc{{"scene", c.scene},
                              {"surface", c.label},
                              {"retro", c.retro},
                              {"true_distance_m", truth->distance_m},
                              {"measured_distance_m", measured},
                              {"start_step", start_step},
                              {"sweep_best_step", sweep.step},
                              {"sweep_best_level", sweep.level},
                              {"true_best_step", truth->best_focus_step}};
            for (int k = 0; k < 3; ++k)
              jc[kNames[k]] = {{"step", runs[k].step},
                               {"level", runs[k].level},
                               {"true_level", runs[k].true_level},
                               {"level_ratio", runs[k].level_ratio},
                               {"step_error", runs[k].step_error},
                               {"device_time_s", runs[k].device_time_s},
                               {"commands", runs[k].commands},
                               {"ok", runs[k].ok},
                               {"path", runs[k].path}};
            jc["fast"]["samples"] = nlohmann::json::array();
            for (const auto& smp : fast_samples)
              jc["fast"]["samples"].push_back(nlohmann::json::array({smp.step, smp.level}));
            cases.push_back(jc);
            if (c.paper_row >= 0) {
              table2_runs[c.paper_row] = runs;
              table2_done[c.paper_row] = true;
              table2_best[c.paper_row] = sweep.step;
              table2_level[c.paper_row] = sweep.level;
            }
          }
        }

        // Table 2 in the paper's layout: its "ours" is the paper's multi-scale method.
        text << "Table 2 (retro tape; level 0..512; step 0..3300). Paper as printed, then the "
                "simulator with the paper's method as \"ours\", then our fast method.\n\n";
        text << "| D (m) | built-in level | built-in step | ours level | ours step | search range "
                "|\n|---|---|---|---|---|---|\n";
        for (const auto& p : kTable2)
          text << "| " << p.distance_m << " | " << p.level << " | " << p.step << " | "
               << p.ours_level << " | " << p.ours_step << " | " << p.range << " |\n";
        text << "| (time) | 15 s | | 1.0 s | | |\n\nSimulated (paper's method; search range = "
                "its eq. 14 coarse span in steps):\n\n| D (m) | built-in level | built-in step | "
                "ours level "
                "| ours step | search range |\n|---|---|---|---|---|---|\n";
        const control::PaperFocusOptions po;
        for (int i = 0; i < 8; ++i) {
          if (!table2_done[i]) {
            text << "| " << kTable2[i].distance_m << " | no target | | | | |\n";
            continue;
          }
          const auto& x = table2_runs[i];
          text << "| " << kTable2[i].distance_m << " | " << x[0].level << " | " << x[0].step
               << " | " << x[1].level << " | " << x[1].step << " | "
               << fmt("%.0f",
                      2 * std::max(po.min_half_range,
                                   std::abs(cal.law.dstep_ddistance(kTable2[i].distance_m)) *
                                       distance_sigma_m(kTable2[i].distance_m)))
               << " |\n";
        }
        auto mean_time = [&](int k) {
          double s = 0;
          int n = 0;
          for (int i = 0; i < 8; ++i)
            if (table2_done[i]) s += table2_runs[i][k].device_time_s, ++n;
          return n ? s / n : 0.0;
        };
        text << "| (mean time) | " << fmt("%.2f s", mean_time(0)) << " | | "
             << fmt("%.2f s", mean_time(1)) << " | | |\n\nSimulated, our fast method:\n\n"
             << "| D (m) | fast level | fast step | time (s) | commands | sweep best level | sweep "
                "best step |\n|---|---|---|---|---|---|---|\n";
        for (int i = 0; i < 8; ++i) {
          if (!table2_done[i]) continue;
          const Run& x = table2_runs[i][2];
          text << "| " << kTable2[i].distance_m << " | " << x.level << " | " << x.step << " | "
               << fmt("%.2f", x.device_time_s) << " | " << x.commands << " | "
               << fmt("%.0f", table2_level[i]) << " | " << table2_best[i] << " |\n";
        }
        text << "\nAll " << times[2].size() << " cases (8 Table 2 tapes + untreated spots with a "
             << "usable return: facing the beam within 60 deg, full-sweep best >= " << o->min_level
             << " counts; " << rejected << " random spots rejected):\n\n"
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
          text << "| " << kNames[k] << " | " << fmt("%.3f", median(times[k])) << " | "
               << fmt("%.3f", tmax) << " | " << fmt("%.0f", median(commands[k])) << " | "
               << fmt("%.3f", rmin) << " | " << fmt("%.0f", emax) << " |\n";
          r.metric(std::string(kNames[k]) + "_median_device_time_s", median(times[k]));
          r.metric(std::string(kNames[k]) + "_max_device_time_s", tmax);
          r.metric(std::string(kNames[k]) + "_median_commands", median(commands[k]));
          r.metric(std::string(kNames[k]) + "_min_level_ratio", rmin);
          r.metric(std::string(kNames[k]) + "_max_step_error", emax);
        }
        int fast_misses = 0;
        for (std::size_t i = 0; i < ratios[2].size(); ++i)
          fast_misses += ratios[2][i] < 0.98 || step_errs[2][i] > 3;
        r.metric("fast_cases_missing_targets", fast_misses);
        r.metric("cases", double(times[2].size()));
        r.metric("calibration_rms_steps", cal.rms_steps);
        r.target("fast_median_device_time_s", "<= 0.3");
        r.target("paper_median_device_time_s", "~1.0");
        r.target("builtin_median_device_time_s", "~15");
        r.target("fast_min_level_ratio", ">= 0.98");
        r.target("fast_max_step_error", "<= 3");
        r.target("fast_cases_missing_targets", "== 0");
        r.details["cases"] = cases;
        r.details["seed"] = o->seed;
        r.details["min_level"] = o->min_level;
        r.text = text.str();
        return r.print(ctx);
      };
    });

}  // namespace
#endif
