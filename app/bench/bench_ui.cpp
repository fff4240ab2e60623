// ldv-bench ui: UI frame time of ldv-workstation under Xvfb at 1280x800 while a mission runs. Runs
// the real workstation executable (next to ldv-bench) with a script that switches automatic mode
// on, and reads the statistics it writes on exit. Frame time is the UI thread's own work per frame
// (poll, snapshot load, texture upload, ImGui build, GL render, swap), not the frame-rate cap.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "cli/registry.h"

namespace {

struct Options {
  int frames = 600;
  double max_fps = 60.0;
  bool demo = false;
  std::string workstation;  // default: ldv-workstation next to this executable
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

LDV_REGISTER_COMMAND(
    bench, "ui", "UI frame time of ldv-workstation under Xvfb at 1280x800 during a mission",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--frames", o->frames, "Frames to run")->check(CLI::PositiveNumber);
      sub.add_option("--max-fps", o->max_fps, "Workstation frame-rate cap (0: none)");
      sub.add_flag("--demo", o->demo, "Drive the UI from the demo link instead of the engine");
      sub.add_option("--workstation", o->workstation, "Path of ldv-workstation");
      return [o](const ldv::cli::Context& ctx) {
        namespace fs = std::filesystem;
        std::error_code ec;
        fs::path ws = o->workstation.empty()
                          ? fs::read_symlink("/proc/self/exe", ec).parent_path() / "ldv-workstation"
                          : fs::path(o->workstation);
        if (!fs::exists(ws)) {
          std::fprintf(stderr, "ldv-bench ui: %s not found (build with LDV_BUILD_GUI=ON)\n",
                       ws.c_str());
          return 1;
        }
        const fs::path tmp =
            fs::temp_directory_path() / ("ldv-bench-ui-" + std::to_string(getpid()));
        fs::create_directories(tmp, ec);
        const fs::path script = tmp / "mission.txt", stats = tmp / "stats.json";
        std::ofstream(script) << "5 action toggle_automatic\n";
        const bool have_display = std::getenv("DISPLAY") && *std::getenv("DISPLAY");
        std::ostringstream cmd;
        if (!have_display) cmd << "xvfb-run -a -s '-screen 0 1280x800x24' ";
        cmd << quote(ws.string()) << " --width 1280 --height 800 --script "
            << quote(script.string()) << " --frames " << o->frames << " --max-fps " << o->max_fps
            << " --stats-json " << quote(stats.string()) << " --screenshot-dir "
            << quote(tmp.string()) << (o->demo ? " --demo" : "") << " > "
            << quote((tmp / "log.txt").string()) << " 2>&1";
        const int rc = std::system(cmd.str().c_str());
        std::ifstream in(stats);
        if (rc != 0 || !in) {
          std::fprintf(stderr, "ldv-bench ui: workstation run failed (exit %d): %s\n", rc,
                       cmd.str().c_str());
          std::ifstream log(tmp / "log.txt");
          std::fprintf(stderr, "%s", std::string(std::istreambuf_iterator<char>(log), {}).c_str());
          return 1;
        }
        const nlohmann::json s = nlohmann::json::parse(in);
        fs::remove_all(tmp, ec);
        ldv::cli::BenchReport r;
        r.bench = "ui";
        r.metric("median_frame_ms", s.value("median_frame_ms", 0.0));
        r.metric("p95_frame_ms", s.value("p95_frame_ms", 0.0));
        r.metric("engine_snapshots_per_s", s.value("engine_snapshots_per_s", 0.0));
        r.target("median_frame_ms", "<= 16");
        r.details = s;
        r.details["display"] = have_display ? "DISPLAY" : "xvfb-run 1280x800x24 (Mesa llvmpipe)";
        std::ostringstream text;
        text << "ldv-workstation, " << s.value("frames", 0) << " frames at 1280x800, cap "
             << o->max_fps
             << " fps, automatic mission running; engine: " << s.value("engine", std::string("?"))
             << "\n";
        r.text = text.str();
        return r.print(ctx);
      };
    });

}  // namespace
