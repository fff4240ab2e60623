// ldv-workstation: the operator GUI (GLFW + OpenGL 3 + Dear ImGui). The UI thread only draws the
// engine's latest snapshot and pushes commands; the engine runs on its own thread.
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <imgui_internal.h>  // the window list, for --stats-json's layout record

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <thread>

#include "engine_wiring.h"
#include "ldv/ui/screenshot.h"
#include "ldv/ui/script.h"
#include "ldv/ui/workstation.h"

namespace {

struct Options {
  ldv::app::EngineOptions engine;
  std::string script;
  int frames = 0;  // 0: until the window closes
  std::string screenshot_dir = "screenshots";
  // imgui.ini: "user" ($XDG_CONFIG_HOME or ~/.config, /ldv-workstation/imgui.ini, created if
  // missing), "none", or a path. Default: "user", but "none" while a script plays (fixed layout).
  std::string ini;
  std::string stats_json;
  double max_fps = 60.0;
  int width = 1280, height = 800;
};

std::string default_ini_path() {
  namespace fs = std::filesystem;
  fs::path dir;
  if (const char* xdg = std::getenv("XDG_CONFIG_HOME"); xdg && *xdg)
    dir = fs::path(xdg) / "ldv-workstation";
  else if (const char* home = std::getenv("HOME"); home && *home)
    dir = fs::path(home) / ".config" / "ldv-workstation";
  else
    return "imgui.ini";
  std::error_code ec;
  fs::create_directories(dir, ec);
  return ec ? std::string("imgui.ini") : (dir / "imgui.ini").string();
}

void glfw_error(int code, const char* text) {
  std::fprintf(stderr, "GLFW error %d: %s\n", code, text);
}

// CPU time of the calling thread: the UI's own work, not the time the scheduler gave to others.
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int run(const Options& o) {
  std::vector<std::string> startup_errors;
  std::optional<ldv::ui::ScriptPlayer> script;
  if (!o.script.empty()) {
    std::string error;
    auto steps = ldv::ui::load_script(o.script, &error);
    if (!steps) {
      std::fprintf(stderr, "ldv-workstation: %s\n", error.c_str());
      return 2;
    }
    script.emplace(std::move(*steps));
  }

  glfwSetErrorCallback(glfw_error);
  if (!glfwInit()) {
    std::fprintf(stderr,
                 "ldv-workstation: cannot open a window (no display?). Run under xvfb-run, or use "
                 "ldv-engine for the headless mission.\n");
    return 1;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 0);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
  GLFWwindow* window = glfwCreateWindow(o.width, o.height, "LDV workstation", nullptr, nullptr);
  if (!window) {
    std::fprintf(stderr, "ldv-workstation: cannot create a %dx%d OpenGL 3.0 window\n", o.width,
                 o.height);
    glfwTerminate();
    return 1;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(0);  // pacing is ours (max_fps), so frame times are not vsync waits

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  // The layout persists in the user's config dir; a scripted run uses a fixed layout instead
  // unless --ini says otherwise. ImGui reads the file at the first frame and writes it every few
  // seconds of changes and at shutdown.
  const std::string ini_choice = !o.ini.empty() ? o.ini : (script ? "none" : "user");
  const std::string ini = ini_choice == "none"   ? std::string()
                          : ini_choice == "user" ? default_ini_path()
                                                 : ini_choice;
  io.IniFilename = ini.empty() ? nullptr : ini.c_str();
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 130");

  ldv::app::EngineHandle engine = ldv::app::start_engine(o.engine);
  ldv::ui::Workstation ws({static_cast<float>(o.width), static_cast<float>(o.height)});
  if (!engine.error.empty()) ws.state().notify(engine.error, now_s());
  glfwSetWindowTitle(window, ("LDV workstation - " + engine.description).c_str());

  int frame = 0;
  int exit_code = 0;
  // What the operator saw go wrong (for --stats-json): frames with a device not "ok", the
  // distinct device states, and the engine log's errors.
  ldv::ui::FrameStats cpu_stats;
  int device_fault_frames = 0;
  std::vector<std::string> device_states_seen, log_errors_seen;
  auto remember = [](std::vector<std::string>& list, const std::string& text) {
    if (list.size() < 20 && std::find(list.begin(), list.end(), text) == list.end())
      list.push_back(text);
  };
  bool quit = false;
  const double frame_budget_s = o.max_fps > 0 ? 1.0 / o.max_fps : 0.0;
  while (!glfwWindowShouldClose(window) && !quit && (o.frames <= 0 || frame < o.frames)) {
    const double t0 = now_s();
    const double c0 = thread_cpu_s();
    glfwPollEvents();
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    if (engine.on_frame) engine.on_frame();
    const ldv::control::SnapshotPtr snap = engine.link ? engine.link->latest() : nullptr;
    if (snap) {
      const auto& d = snap->devices;
      bool fault = false;
      // Playing on the null sink (no sound card, or --audio null) is a choice, not a fault.
      const bool null_sink = d.audio_status.rfind("null sink", 0) == 0 ||
                             d.audio_status.rfind("no sound card", 0) == 0;
      for (const auto* st : {&d.camera_status, &d.ptu_status, &d.ldv_status, &d.audio_status})
        if (!st->empty() && *st != "ok" && !(st == &d.audio_status && null_sink)) {
          fault = true;
          remember(device_states_seen, *st);
        }
      device_fault_frames += fault;
      for (const auto& line : snap->log)
        if (line.level == "error") remember(log_errors_seen, line.text);
    }
    if (script) {
      std::vector<std::string> errors;
      script->inject_input(frame, io, ws.state().view, snap.get(), errors);
      for (auto& e : errors) ws.state().notify(e, t0);
    }
    ImGui::NewFrame();
    ws.draw(snap, *engine.link, t0);
    std::vector<std::string> shots;
    if (script) {
      for (const auto& step : script->commands_due(frame)) {
        if (step.verb == "action")
          ws.perform(*ldv::ui::action_by_name(step.args[0]), *engine.link);
        else if (step.verb == "screenshot")
          shots.push_back(step.args[0]);
        else if (step.verb == "quit")
          quit = true;
      }
    }
    ImGui::Render();
    int fb_w = 0, fb_h = 0;
    glfwGetFramebufferSize(window, &fb_w, &fb_h);
    glViewport(0, 0, fb_w, fb_h);
    glClearColor(0.08f, 0.08f, 0.09f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    const double t_drawn = now_s();
    const double c_drawn = thread_cpu_s();
    for (const auto& name : shots) {
      std::string error;
      if (!ldv::ui::save_screenshot(o.screenshot_dir, name, fb_w, fb_h, ws, &error)) {
        ws.state().notify(error, t0);
        std::fprintf(stderr, "ldv-workstation: %s\n", error.c_str());
        exit_code = 1;
      }
    }
    const double t_shot = now_s();
    const double c_shot = thread_cpu_s();
    glfwSwapBuffers(window);
    const double t1 = now_s();
    // Frame time: the UI's own work (screenshots excluded), not the pacing sleep below.
    ws.state().stats.add_frame_ms(1000.0 * ((t1 - t0) - (t_shot - t_drawn)));
    // The same frame in UI-thread CPU time (Mesa's llvmpipe rasterises in its own threads, so
    // this leaves out most of the GL rendering): what the UI costs when the machine is loaded.
    cpu_stats.add_frame_ms(1000.0 * ((thread_cpu_s() - c0) - (c_shot - c_drawn)));
    ++frame;
    if (frame_budget_s > 0) {
      const double left = frame_budget_s - (now_s() - t0);
      if (left > 0) std::this_thread::sleep_for(std::chrono::duration<double>(left));
    }
  }

  if (!o.stats_json.empty()) {
    const auto& st = ws.state().stats;
    nlohmann::json j{{"frames", frame},
                     {"median_frame_ms", st.median_ms()},
                     {"p95_frame_ms", st.p95_ms()},
                     {"median_frame_cpu_ms", cpu_stats.median_ms()},
                     {"p95_frame_cpu_ms", cpu_stats.p95_ms()},
                     {"engine_snapshots_per_s", st.snapshots_per_s()},
                     {"engine", engine.description},
                     {"frame_texture_creations", ws.frame_texture().creations()},
                     {"frame_texture_uploads", ws.frame_texture().uploads()}};
    if (const auto& s = ws.drawn_snapshot()) j["engine_ticks_per_s"] = s->engine_ticks_per_s;
    j["engine_error"] = engine.error;
    j["ini"] = ini;
    j["notices"] = nlohmann::json::array();
    for (const auto& n : ws.state().notices) j["notices"].push_back(n.text);
    j["device_fault_frames"] = device_fault_frames;
    j["device_states_seen"] = device_states_seen;
    j["log_errors_seen"] = log_errors_seen;
    // Top-level windows as drawn in the last frame (pos and size, screen pixels).
    nlohmann::json windows = nlohmann::json::object();
    for (const ImGuiWindow* w : ImGui::GetCurrentContext()->Windows)
      if (!(w->Flags & (ImGuiWindowFlags_ChildWindow | ImGuiWindowFlags_Tooltip)) && w->Active)
        windows[w->Name] = {w->Pos.x, w->Pos.y, w->Size.x, w->Size.y};
    j["windows"] = windows;
    std::ofstream(o.stats_json) << j.dump(2) << "\n";
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  engine = {};  // stop the engine thread before the window goes
  glfwDestroyWindow(window);
  glfwTerminate();
  for (const auto& n : ws.state().notices)
    std::fprintf(stderr, "ldv-workstation: %s\n", n.text.c_str());
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"ldv-workstation: operator GUI for vision-aided laser Doppler vibrometry"};
  auto* scene_opt = app.add_option("--scene", o.engine.scene, "Simulated scene file");
  app.add_option("--devices", o.engine.devices_config,
                 "Device configuration file (JSON, e.g. assets/devices/emulated.json: real "
                 "drivers and emulators on the simulated scene; docs/devices.md)")
      ->check(CLI::ExistingFile);
  app.add_option("--calibration", o.engine.calibration, "Rig calibration file");
  app.add_option("--fault", o.engine.faults,
                 "Inject a device fault DEVICE:KIND:START_S:DURATION_S (device time from start-up; "
                 "e.g. ldv:disconnect:1:3; repeatable; ldv/devices/fault_injection.h)");
  app.add_option("--audio", o.engine.audio,
                 "Live audio output: auto (PortAudio, else a null sink), portaudio or null")
      ->check(CLI::IsMember({"auto", "portaudio", "null"}));
  app.add_flag("--demo", o.engine.demo, "Use the demo link (fabricated snapshots), no engine");
  app.add_flag("--lockstep", o.engine.lockstep, "Demo link: one tick per UI frame (deterministic)");
  app.add_option("--script", o.script, "Scripted operator actions (see ui/include/ldv/ui/script.h)")
      ->check(CLI::ExistingFile);
  app.add_option("--frames", o.frames, "Stop after N frames (0: run until closed)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--screenshot-dir", o.screenshot_dir, "Folder for script screenshots");
  app.add_option("--ini", o.ini,
                 "Window layout file: 'user' ($XDG_CONFIG_HOME/ldv-workstation/imgui.ini, the "
                 "default without --script), 'none' (the default with --script), or a path");
  app.add_option("--stats-json", o.stats_json, "Write frame-time statistics here on exit");
  app.add_option("--max-fps", o.max_fps, "Frame-rate cap (0: none)")->check(CLI::NonNegativeNumber);
  app.add_option("--width", o.width, "Window width")->check(CLI::PositiveNumber);
  app.add_option("--height", o.height, "Window height")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  o.engine.scene_given = scene_opt->count() > 0;
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ldv-workstation: %s\n", e.what());
    return 1;
  }
}
