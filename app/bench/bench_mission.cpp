// ldv-bench mission: the automatic mission on the simulated corridor over several seeds, ours
// (model-based pointing + fast focus) against the paper's sequence (incremental pointing + the
// multi-scale focus) on the same scene and seeds: device time from the first person detection to
// listening on the chosen surface, and how often the chosen surface is the one whose true level
// (simulator truth at best focus, at the spots that were read) is the highest of the candidates.
#if __has_include("sim_mission.h")
#include <algorithm>
#include <cstdio>
#include <memory>
#include <sstream>
#include <vector>

#include "cli/registry.h"
#include "sim_mission.h"

namespace {

struct Options {
  std::string scene = "corridor";
  int seeds = 20;
  std::uint64_t first_seed = 100;  // seeds first_seed .. first_seed + seeds - 1
  double duration_s = 90;
  bool baseline = true;
  bool zoomed_watch = false;  // ldv::control::use_zoomed_watch
  bool head_watch = true;     // ldv::control::MissionOptions::watch_heads
};

double median(std::vector<double> v) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

LDV_REGISTER_COMMAND(
    bench, "mission", "Automatic mission: detection-to-listening time and best-surface rate",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--scene", o->scene, "Scene");
      sub.add_option("--seeds", o->seeds, "Number of seeds")->check(CLI::Range(1, 1000));
      sub.add_option("--first-seed", o->first_seed, "First seed");
      sub.add_option("--duration", o->duration_s, "Device-time limit per mission (s)")
          ->check(CLI::PositiveNumber);
      sub.add_flag("!--no-baseline", o->baseline, "Skip the paper's sequence");
      sub.add_flag("--zoomed-watch", o->zoomed_watch,
                   "Watch the view zoomed on the person only (the default before session 13)");
      // The wide watch is the default; the flag stays so that older commands still run.
      sub.add_flag("--wide-watch")->description("The wide watch (the default)");
      sub.add_flag("!--no-head-watch", o->head_watch,
                   "Do not keep the beam off the heads seen in the reference (before session 14)");
      return [o](const ldv::cli::Context& ctx) {
        ldv::cli::BenchReport r;
        r.bench = "mission";
        struct Arm {
          const char* name;
          ldv::control::FocusStrategy focus;
          ldv::control::PointingMethod pointing;
          bool zoomed_watch;
          std::vector<double> times;
          int listened = 0, best = 0, runs = 0, refused = 0, measured = 0;
        };
        std::vector<Arm> arms{{"ours", ldv::control::FocusStrategy::fast,
                               ldv::control::PointingMethod::model, o->zoomed_watch}};
        // The paper's sequence in the paper's view, zoomed on the person: in the wide view its
        // first move (half the camera's angles) and 1/m steps cross the zones of the person
        // the interlock sees there, and it reached listening in none of the 20 missions.
        if (o->baseline)
          arms.push_back({"baseline", ldv::control::FocusStrategy::paper,
                          ldv::control::PointingMethod::paper, true});
        nlohmann::json runs = nlohmann::json::array();
        for (int k = 0; k < o->seeds; ++k) {
          for (auto& arm : arms) {
            ldv::app::SimMissionConfig c;
            c.scene = o->scene;
            c.seed = o->first_seed + std::uint64_t(k);
            c.mission.focus = arm.focus;
            c.mission.pointing = arm.pointing;
            c.mission.duration_s = o->duration_s;
            c.mission.max_listen_s = 0.5;  // only the time to listening is measured here
            if (arm.zoomed_watch) ldv::control::use_zoomed_watch(c.mission);
            c.mission.watch_heads = o->head_watch;
            auto res = ldv::app::run_sim_mission(c);
            if (!res) {
              std::fprintf(stderr, "mission: %s\n", res.status().to_string().c_str());
              return 1;
            }
            ++arm.runs;
            const double t = res->report.detection_to_listening_s();
            if (t >= 0) {
              ++arm.listened;
              arm.times.push_back(t);
            }
            arm.best += res->chose_truly_best_first;
            arm.refused += res->report.refused_moves;
            if (!res->report.selections.empty())
              for (const auto& cand : res->report.selections.front().candidates)
                arm.measured += cand.focus_step.has_value();
            auto j = ldv::app::to_json(*res);
            j["seed"] = c.seed;
            j["arm"] = arm.name;
            runs.push_back(j);
          }
        }
        std::ostringstream text;
        text << "Automatic mission on " << o->scene << ", " << o->seeds
             << " seeds (device time)\n\n| arm | runs | reached listening | median detection to "
                "listening s | chose the truly best surface |\n|---|---|---|---|---|\n";
        for (const auto& arm : arms) {
          char b[256];
          std::snprintf(b, sizeof b, "| %s | %d | %d | %.2f | %d |\n", arm.name, arm.runs,
                        arm.listened, median(arm.times), arm.best);
          text << b;
        }
        const Arm& ours = arms[0];
        r.metric("median_detection_to_listening_s", median(ours.times));
        r.metric("best_surface_rate", ours.runs ? double(ours.best) / ours.runs : 0);
        r.metric("listening_rate", ours.runs ? double(ours.listened) / ours.runs : 0);
        r.metric("refused_moves", ours.refused);
        // The hypothesis-and-test needs candidates measured: refused or lost ones are not.
        r.metric("measured_candidates_per_selection",
                 ours.runs ? double(ours.measured) / ours.runs : 0);
        if (arms.size() > 1) {
          const Arm& base = arms[1];
          r.metric("baseline_median_detection_to_listening_s", median(base.times));
          r.metric("baseline_best_surface_rate", base.runs ? double(base.best) / base.runs : 0);
          r.metric("baseline_listening_rate", base.runs ? double(base.listened) / base.runs : 0);
          if (median(ours.times) > 0 && median(base.times) > 0)
            r.metric("speedup_vs_baseline", median(base.times) / median(ours.times));
        }
        r.target("median_detection_to_listening_s", "<= 5");
        r.target("best_surface_rate", ">= 0.9");
        r.details["runs"] = runs;
        r.text = text.str();
        return r.print(ctx);
      };
    });

}  // namespace
#endif
