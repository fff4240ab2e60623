// ldv-engine mission: the automatic workflow headless on a simulated scene, in fast device time.
// Writes DIR/report.json (every candidate with the simulator's truth beside it, the chosen
// surface, step timings), DIR/report.md (Table 4 in the paper's layout) and DIR/audio.wav (the
// voice recovered while listening).
// --devices FILE (a device configuration, JSON as in assets/devices/emulated.json; docs/devices.md)
// runs the same mission through the devices the file names: with emulated devices, the real
// drivers talk to emulators backed by the simulated world of --scene/--seed (the file's scene and
// seed when those options are not given), and the report's truth still comes from that world.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "cli/registry.h"
#if __has_include("sim_mission.h")
#include "sim_mission.h"

namespace {

struct Options {
  std::string scene = "corridor";
  double duration_s = 30;
  std::string out_dir;
  std::uint64_t seed = 1;
  std::string focus = "fast";
  std::string pointing = "model";
  std::string calibration;
  int candidates = 4;
  bool verbose = false;
  bool no_audio = false;
  bool zoomed_watch = false;  // ldv::control::use_zoomed_watch
  std::string devices;
};

LDV_REGISTER_COMMAND(
    engine, "mission", "Run the automatic workflow headless on a simulated scene",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      auto* scene_opt =
          sub.add_option("--scene", o->scene, "Scene file, or a name in assets/scenes/");
      sub.add_option("--duration", o->duration_s, "Device time to run (s)")
          ->check(CLI::PositiveNumber);
      sub.add_option("--out", o->out_dir, "Output folder")->required();
      auto* seed_opt = sub.add_option("--seed", o->seed, "Simulator seed");
      sub.add_option("--devices", o->devices,
                     "Device configuration file (JSON, e.g. assets/devices/emulated.json): run "
                     "through its drivers / emulators")
          ->check(CLI::ExistingFile);
      sub.add_option("--focus", o->focus, "Focus strategy")
          ->check(CLI::IsMember({"builtin", "paper", "fast"}));
      sub.add_option("--pointing", o->pointing, "Pointing method")
          ->check(CLI::IsMember({"paper", "model"}));
      sub.add_option("--calibration", o->calibration,
                     "Calibration file (default: the scene rig, dev only)");
      sub.add_option("--candidates", o->candidates, "Surfaces tested per selection")
          ->check(CLI::Range(1, 16));
      sub.add_flag("--verbose", o->verbose, "Print the mission's log to stderr");
      sub.add_flag("--no-audio", o->no_audio, "Do not write audio.wav");
      sub.add_flag("--zoomed-watch", o->zoomed_watch,
                   "Watch the view zoomed on the person only (the default before session 13)");
      // The wide watch is the default; the flag stays so that older commands still run.
      sub.add_flag("--wide-watch")->description("The wide watch (the default)");
      return [o, scene_opt, seed_opt](const ldv::cli::Context& ctx) {
        namespace fs = std::filesystem;
        std::error_code ec;
        fs::create_directories(o->out_dir, ec);
        if (ec) {
          std::fprintf(stderr, "mission: cannot create %s: %s\n", o->out_dir.c_str(),
                       ec.message().c_str());
          return 1;
        }
        ldv::app::SimMissionConfig c;
        c.scene = o->scene;
        c.seed = o->seed;
        c.calibration_path = o->calibration;
        c.log_to_stderr = o->verbose;
        c.devices_config = o->devices;
        c.scene_from_devices = scene_opt->count() == 0;
        c.seed_from_devices = seed_opt->count() == 0;
        c.mission.duration_s = o->duration_s;
        c.mission.max_candidates = o->candidates;
        if (o->zoomed_watch) ldv::control::use_zoomed_watch(c.mission);
        c.mission.focus = *ldv::control::focus_strategy_from_string(o->focus);
        c.mission.pointing = o->pointing == "paper" ? ldv::control::PointingMethod::paper
                                                    : ldv::control::PointingMethod::model;
        if (!o->no_audio) c.audio_wav_path = (fs::path(o->out_dir) / "audio.wav").string();
        auto r = ldv::app::run_sim_mission(c);
        if (!r) {
          std::fprintf(stderr, "mission: %s\n", r.status().to_string().c_str());
          return 1;
        }
        const auto j = ldv::app::to_json(*r);
        std::ofstream(fs::path(o->out_dir) / "report.json") << j.dump(2) << "\n";
        std::ofstream(fs::path(o->out_dir) / "report.md") << ldv::app::table4_markdown(*r);
        if (ctx.json)
          std::printf("%s\n", j.dump().c_str());
        else
          std::printf("%s\nwrote %s/report.json, report.md, audio.wav\n",
                      ldv::app::table4_markdown(*r).c_str(), o->out_dir.c_str());
        return r->report.status.ok() ? 0 : 2;
      };
    });

}  // namespace
#endif
