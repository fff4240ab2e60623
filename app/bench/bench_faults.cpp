// ldv-bench faults: a long unattended mission (default 30 min of device time, fast clock) on the
// simulated corridor with device faults injected at a few per minute (issue #10): timeouts,
// disconnects, a stuck PTU or focus motor, corrupted and missing camera frames, velocity gaps
// and timeouts (ldv/devices/fault_injection.h wraps the simulated devices; the simulator's physics
// is untouched). The mission (control::run_mission) reports, retries and restarts through its
// device guard (ldv/control/device_guard.h).
//
// The mission runs in a child process so that a crash is counted instead of ending the bench: a
// child killed by a signal is a crash, and a child whose device time stops advancing for
// --hang-wall-s seconds of wall time is a hang. Memory is the
// child's resident set size, sampled every minute of device time; growth is measured from the
// sample after the first 5 minutes (caches filled) to the end.
//
// Counted per fault: injected (at least one device call met it), recovered (after it ended, its
// device answered normally again while the mission still ran). audio_lost_s is the velocity lost
// to faults while listening: samples cut by gaps and timeouts, plus the listening blocks the
// mission could not read (their length).
#if __has_include("ldv/sim/sim_devices.h") && __has_include("ldv/control/mission.h")
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/registry.h"
#include "ldv/control/mission.h"
#include "ldv/devices/clock.h"
#include "ldv/devices/fault_injection.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/truth.h"
#include "ldv/sim/world.h"

namespace {

struct Options {
  std::string scene = "corridor";
  std::uint64_t seed = 1;
  double duration_s = 1800;
  double per_minute = 3;
  double hang_wall_s = 120;
  bool in_process = false;
};

double rss_mb() {
  std::ifstream f("/proc/self/statm");
  long pages = 0, resident = 0;
  f >> pages >> resident;
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

// A clock that calls `tick` whenever a whole minute of device time has passed.
class MinuteClock final : public ldv::Clock {
 public:
  std::function<void(double minute_s)> tick;
  double now_s() const override { return inner_.now_s(); }
  bool sleep_until(double t_s, std::stop_token stop = {}) override {
    const bool r = inner_.sleep_until(t_s, stop);
    while (tick && inner_.now_s() >= next_) {
      tick(next_);
      next_ += 60.0;
    }
    return r;
  }
  bool is_fast() const override { return true; }

 private:
  ldv::FastClock inner_;
  double next_ = 60.0;
};

// The mission with faults, in this process; returns the result as JSON.
nlohmann::json run_faulty_mission(const Options& o, std::atomic<double>* device_time) {
  using nlohmann::json;
  auto clock = std::make_shared<MinuteClock>();
  std::shared_ptr<ldv::sim::World> world;
  ldv::DeviceSet sim =
      ldv::sim::make_sim_devices_from_scene(ldv::sim::scene_path(o.scene), clock, o.seed, &world);
  const auto calib = ldv::sim::dev_calibration_from_scene(*world);
  // Faults from the 10th second on (the first detection is not the subject here).
  auto plan = ldv::random_fault_plan(o.seed * 7919 + 1, 10.0, o.duration_s, o.per_minute);
  auto injector = std::make_shared<ldv::FaultInjector>(clock, plan);
  ldv::DeviceSet d = ldv::with_faults(sim, injector);

  std::vector<double> rss;
  clock->tick = [&](double) {
    rss.push_back(rss_mb());
    if (device_time) device_time->store(clock->now_s());
  };
  ldv::control::MissionOptions mo;
  mo.duration_s = o.duration_s;
  mo.detect_timeout_s = o.duration_s;  // unattended: keep looking for the person
  std::string phase;
  double listen_block_s = mo.listen_block_s, listening_s = 0, listening_since = -1;
  double blocks_s = 0, dropped_s = 0;
  long warnings = 0;
  ldv::control::MissionHooks hooks;
  hooks.on_phase = [&](const std::string& p) {
    if (device_time) device_time->store(clock->now_s());
    if (phase == "listening" && listening_since >= 0)
      listening_s += clock->now_s() - listening_since;
    phase = p;
    listening_since = p == "listening" ? clock->now_s() : -1;
  };
  hooks.on_velocity = [&](const ldv::VelocityBlock& b) {
    blocks_s += double(b.volts.size()) / b.sample_rate_hz;
    dropped_s += double(b.dropped_samples) / b.sample_rate_hz;
    if (device_time) device_time->store(clock->now_s());
  };
  hooks.on_log = [&](const std::string& level, const std::string&) { warnings += level == "warn"; };
  const double rss_start = rss_mb();
  const auto rep = ldv::control::run_mission(d, calib, mo, hooks);
  if (phase == "listening" && listening_since >= 0) listening_s += clock->now_s() - listening_since;
  const double rss_end = rss_mb();

  json out;
  out["status"] = rep.status.to_string();
  out["end_s"] = clock->now_s();
  out["restarts"] = rep.restarts;
  out["selections"] = rep.selections.size();
  out["device_failures"] = rep.device_failures;
  out["device_retries"] = rep.device_retries;
  out["device_recovered"] = rep.device_recovered;
  out["device_gave_up"] = rep.device_gave_up;
  out["warnings_logged"] = warnings;
  out["listening_s"] = listening_s;
  out["velocity_read_s"] = blocks_s;
  // Listening time the mission got no samples for (failed reads), and samples cut inside blocks.
  out["listening_unread_s"] = std::max(0.0, listening_s - blocks_s);
  out["dropped_in_blocks_s"] = dropped_s;
  out["listen_block_s"] = listen_block_s;
  out["rss_start_mb"] = rss_start;
  out["rss_end_mb"] = rss_end;
  out["rss_mb_per_minute"] = rss;
  json faults = json::array();
  int injected = 0, recovered = 0;
  for (const auto& r : injector->records()) {
    injected += r.injected();
    recovered += r.injected() && r.recovered();
    faults.push_back({{"start_s", r.event.start_s},
                      {"duration_s", r.event.duration_s},
                      {"device", ldv::to_string(r.event.device)},
                      {"kind", ldv::to_string(r.event.kind)},
                      {"calls_affected", r.calls_affected},
                      {"recovered_s", r.recovered_s}});
  }
  out["faults_planned"] = plan.size();
  out["faults_injected"] = injected;
  out["faults_recovered"] = recovered;
  out["faults"] = faults;
  out["lost_samples_s"] = double(injector->lost_samples()) / sim.velocity->sample_rate_hz();
  return out;
}

LDV_REGISTER_COMMAND(
    bench, "faults",
    "Long mission with injected device faults: crashes, hangs, recovery, memory, audio lost",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--scene", o->scene, "Scene");
      sub.add_option("--seed", o->seed, "Seed (simulator and fault plan)");
      sub.add_option("--duration", o->duration_s, "Mission length, device time (s)")
          ->check(CLI::Range(30.0, 86400.0));
      sub.add_option("--per-minute", o->per_minute, "Faults per minute of device time")
          ->check(CLI::Range(0.0, 60.0));
      sub.add_option("--hang-wall-s", o->hang_wall_s,
                     "Wall seconds without device-time progress that count as a hang")
          ->check(CLI::PositiveNumber);
      sub.add_flag("--in-process", o->in_process, "Run without a child process (debugging)");
      return [o](const ldv::cli::Context& ctx) {
        using nlohmann::json;
        const auto wall0 = std::chrono::steady_clock::now();
        int crashes = 0, hangs = 0;
        json res;
        if (o->in_process) {
          res = run_faulty_mission(*o, nullptr);
        } else {
          int fds[2];
          if (pipe(fds) != 0) {
            std::perror("faults: pipe");
            return 1;
          }
          std::fflush(nullptr);
          const pid_t pid = fork();
          if (pid < 0) {
            std::perror("faults: fork");
            return 1;
          }
          if (pid == 0) {
            close(fds[0]);
            std::atomic<double> device_time{0.0};
            std::atomic<bool> done{false};
            // Hang watchdog: device time must keep moving.
            std::thread watchdog([&] {
              double last = -1;
              auto since = std::chrono::steady_clock::now();
              while (!done) {
                std::this_thread::sleep_for(std::chrono::milliseconds(200));
                const double t = device_time.load();
                const auto now = std::chrono::steady_clock::now();
                if (t != last) {
                  last = t;
                  since = now;
                } else if (std::chrono::duration<double>(now - since).count() > o->hang_wall_s) {
                  const std::string msg =
                      "{\"hang\": true, \"device_time_s\": " + std::to_string(t) + "}";
                  (void)!write(fds[1], msg.data(), msg.size());
                  _exit(3);
                }
              }
            });
            std::string msg;
            try {
              msg = run_faulty_mission(*o, &device_time).dump();
            } catch (const std::exception& e) {
              msg = json{{"exception", e.what()}}.dump();
            }
            done = true;
            watchdog.join();
            std::size_t off = 0;
            while (off < msg.size()) {
              const ssize_t n = write(fds[1], msg.data() + off, msg.size() - off);
              if (n <= 0) break;
              off += std::size_t(n);
            }
            close(fds[1]);
            _exit(0);
          }
          close(fds[1]);
          std::string text;
          char buf[65536];
          for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;)
            text.append(buf, std::size_t(n));
          close(fds[0]);
          int wst = 0;
          waitpid(pid, &wst, 0);
          if (WIFSIGNALED(wst)) {
            ++crashes;
            std::fprintf(stderr, "faults: the mission crashed (signal %d)\n", WTERMSIG(wst));
          } else if (WIFEXITED(wst) && WEXITSTATUS(wst) == 3) {
            ++hangs;
            std::fprintf(stderr, "faults: the mission hung: %s\n", text.c_str());
          }
          if (!crashes && !hangs) {
            try {
              res = json::parse(text);
            } catch (const std::exception& e) {
              std::fprintf(stderr, "faults: unreadable child result: %s\n", e.what());
              ++crashes;
            }
          }
          if (res.contains("exception")) {
            ++crashes;
            std::fprintf(stderr, "faults: the mission threw: %s\n",
                         res["exception"].get<std::string>().c_str());
          }
        }
        const double wall_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        ldv::cli::BenchReport r;
        r.bench = "faults";
        r.metric("crashes", crashes);
        r.metric("hangs", hangs);
        r.metric("wall_time_s", wall_s);
        if (res.contains("faults_injected")) {
          // Growth from the 5-minute sample (caches warm) to the end of the run.
          const auto& mem = res["rss_mb_per_minute"];
          const double warm =
              mem.size() > 5 ? mem[4].get<double>() : res["rss_start_mb"].get<double>();
          const double end = res["rss_end_mb"].get<double>();
          r.metric("faults_injected", res["faults_injected"].get<int>());
          r.metric("faults_recovered", res["faults_recovered"].get<int>());
          r.metric("faults_planned", double(res["faults_planned"].get<std::size_t>()));
          r.metric("memory_growth_pct", 100.0 * (end - warm) / warm);
          r.metric("rss_end_mb", end);
          r.metric("audio_lost_s",
                   res["lost_samples_s"].get<double>() + res["listening_unread_s"].get<double>());
          r.metric("listening_s", res["listening_s"].get<double>());
          r.metric("device_time_s", res["end_s"].get<double>());
          r.metric("restarts", res["restarts"].get<int>());
          r.metric("device_retries", double(res["device_retries"].get<long>()));
          r.metric("device_recovered_by_retry", double(res["device_recovered"].get<long>()));
          r.metric("device_calls_given_up", double(res["device_gave_up"].get<long>()));
          r.metric("selections", double(res["selections"].get<std::size_t>()));
          r.details["run"] = res;
        }
        r.target("crashes", "== 0");
        r.target("hangs", "== 0");
        r.target("faults_recovered", "== faults_injected");
        r.target("memory_growth_pct", "< 5");
        std::ostringstream text;
        text << "Mission of " << o->duration_s << " s device time on " << o->scene << " (seed "
             << o->seed << ") with " << o->per_minute << " faults per minute\n";
        if (res.contains("status"))
          text << "mission status: " << res["status"].get<std::string>() << "\n";
        r.text = text.str();
        return r.print(ctx);
      };
    });

}  // namespace
#endif
