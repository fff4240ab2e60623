// Checks what one ldv-workstation run wrote with --stats-json: frame count, engine, notices shown
// to the operator, device faults seen, and where the windows were. Prints every value it compares.
// Usage: ui_run_check STATS.json [--frames N] [--engine-contains TEXT] [--no-engine]
//          [--notice-contains TEXT] [--snapshots] [--device-faults] [--ini-exists]
//          [--window-moved NAME X Y]      NAME is more than 20 px from (X, Y)
//          [--window-as NAME OTHER.json]  NAME is where OTHER.json had it (within 1 px)
//          [--wizard SHOT.json STEP MIN_PROGRESS TEXT]  the screenshot's snapshot shows the
//              calibration wizard at STEP, progress >= MIN_PROGRESS, an instruction containing
//              TEXT and no error
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

int failures = 0;

void expect(bool ok, const std::string& what) {
  std::printf("  [%s] %s\n", ok ? "ok" : "FAIL", what.c_str());
  if (!ok) ++failures;
}

nlohmann::json load(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "ui_run_check: cannot read %s\n", path.c_str());
    std::exit(1);
  }
  return nlohmann::json::parse(in);
}

std::string pos_text(const nlohmann::json& w) {
  if (!w.is_array() || w.size() < 2) return "(absent)";
  return "(" + std::to_string(w[0].get<double>()) + ", " + std::to_string(w[1].get<double>()) + ")";
}

bool any_contains(const nlohmann::json& list, const std::string& text) {
  for (const auto& n : list)
    if (n.get<std::string>().find(text) != std::string::npos) return true;
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: ui_run_check STATS.json [checks...]\n");
    return 2;
  }
  const nlohmann::json s = load(argv[1]);
  const auto& windows = s["windows"];
  const auto& notices = s["notices"];
  std::printf("%s: %d frames, engine '%s', %zu notice(s)\n", argv[1], s.value("frames", 0),
              s.value("engine", std::string()).c_str(), notices.size());
  for (const auto& n : notices) std::printf("    notice: %s\n", n.get<std::string>().c_str());
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto arg = [&](int k) -> std::string {
      if (i + k >= argc) {
        std::fprintf(stderr, "ui_run_check: %s needs more arguments\n", a.c_str());
        std::exit(2);
      }
      return argv[i + k];
    };
    if (a == "--frames") {
      const int want = std::stoi(arg(1));
      expect(s.value("frames", 0) == want,
             "frames " + std::to_string(s.value("frames", 0)) + " == " + std::to_string(want));
      i += 1;
    } else if (a == "--engine-contains") {
      const std::string e = s.value("engine", std::string());
      expect(e.find(arg(1)) != std::string::npos, "engine '" + e + "' contains '" + arg(1) + "'");
      expect(s.value("engine_error", std::string()).empty(),
             "no engine start error ('" + s.value("engine_error", std::string()) + "')");
      i += 1;
    } else if (a == "--no-engine") {
      expect(s.value("engine", std::string()) == "no engine" &&
                 !s.value("engine_error", std::string()).empty(),
             "no engine, with a start error ('" + s.value("engine_error", std::string()) + "')");
    } else if (a == "--notice-contains") {
      expect(any_contains(notices, arg(1)), "a notice shown in the UI contains '" + arg(1) + "'");
      i += 1;
    } else if (a == "--snapshots") {
      const double rate = s.value("engine_snapshots_per_s", 0.0);
      expect(rate > 0, "engine snapshots reached the UI: " + std::to_string(rate) + " per s");
    } else if (a == "--device-faults") {
      const int frames = s.value("device_fault_frames", 0);
      std::string seen;
      for (const auto& t : s["device_states_seen"]) seen += " [" + t.get<std::string>() + "]";
      for (const auto& t : s["log_errors_seen"]) seen += " {" + t.get<std::string>() + "}";
      expect(frames > 0 || !s["log_errors_seen"].empty(),
             "device faults shown: " + std::to_string(frames) + " frame(s) with a device not ok;" +
                 seen);
    } else if (a == "--ini-exists") {
      const std::string ini = s.value("ini", std::string());
      expect(!ini.empty() && std::filesystem::exists(ini), "layout file '" + ini + "' exists");
    } else if (a == "--window-moved") {
      const std::string name = arg(1);
      const double x = std::stod(arg(2)), y = std::stod(arg(3));
      const auto w = windows.contains(name) ? windows[name] : nlohmann::json();
      const bool ok =
          w.is_array() && std::hypot(w[0].get<double>() - x, w[1].get<double>() - y) > 20;
      expect(ok, "window '" + name + "' at " + pos_text(w) + ", moved from (" + arg(2) + ", " +
                     arg(3) + ")");
      i += 3;
    } else if (a == "--window-as") {
      const std::string name = arg(1);
      const nlohmann::json other = load(arg(2));
      const auto w = windows.contains(name) ? windows[name] : nlohmann::json();
      const auto o = other["windows"].contains(name) ? other["windows"][name] : nlohmann::json();
      const bool ok = w.is_array() && o.is_array() &&
                      std::abs(w[0].get<double>() - o[0].get<double>()) <= 1 &&
                      std::abs(w[1].get<double>() - o[1].get<double>()) <= 1;
      expect(ok,
             "window '" + name + "' at " + pos_text(w) + ", as in " + arg(2) + " " + pos_text(o));
      i += 2;
    } else if (a == "--wizard") {
      const nlohmann::json shot = load(arg(1));
      const auto& w = shot["snapshot"]["wizard"];
      const std::string step = w.value("step", std::string());
      const std::string text = w.value("instruction", std::string());
      const std::string error = w.value("last_error", std::string());
      const double progress = w.value("progress", 0.0);
      expect(w.value("active", false) && step == arg(2),
             "wizard active at step '" + step + "' (want '" + arg(2) + "')");
      expect(progress >= std::stod(arg(3)) - 1e-9,
             "wizard progress " + std::to_string(progress) + " >= " + arg(3));
      expect(text.find(arg(4)) != std::string::npos,
             "wizard instruction '" + text + "' contains '" + arg(4) + "'");
      expect(error.empty(), "no wizard error ('" + error + "')");
      i += 4;
    } else {
      std::fprintf(stderr, "ui_run_check: unknown check %s\n", a.c_str());
      return 2;
    }
  }
  std::printf("%d failure(s)\n", failures);
  return failures == 0 ? 0 : 1;
}
