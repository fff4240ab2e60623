// ldv-bench drivers: the device protocols end to end.
//  - decoder_cases: every codec run over generated valid packets (round trips) and their damaged
//    variants (each byte replaced by 0xA5, every truncation); decoder_failures counts a damaged
//    packet accepted as a different valid one, or a valid one not decoded back.
//  - faults: emulated devices backed by the simulator (assets/devices/emulated.json), each fault
//    kind injected on each device's next reply, then the operation must succeed with the right
//    read-back: faults_injected / faults_recovered.
//  - the same short device script run directly on the simulator and through the emulated devices
//    (same scene, same seed): differences in positions, focus and level.
//  - the same seeded mission (app/sim_mission, control::run_mission) run directly on the
//    simulator and through the emulated devices of --devices: same_chosen_surface (1/0, by the
//    truth surface of each run's chosen candidate, over every seed given) and
//    max_distance_difference_m (over surfaces both runs measured, candidates paired by their
//    truth surface), with both runs' device times step by step.
#if __has_include("ldv/drivers/make_devices.h")
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli/registry.h"
#include "ldv/drivers/make_devices.h"
#include "ldv/drivers/polytec_codec.h"
#include "ldv/drivers/ptu_codec.h"
#include "ldv/drivers/visca_codec.h"
#if __has_include("sim_mission.h")
#include "sim_mission.h"
#define LDV_BENCH_DRIVERS_HAS_MISSION 1
#endif

namespace {

using namespace ldv;
using namespace ldv::drivers;

struct Options {
  std::string devices = std::string(LDV_SOURCE_DIR) + "/assets/devices/emulated.json";
  int repeats = 2;
  bool skip_faults = false;
  std::vector<std::uint64_t> mission_seeds;  // empty: the file's seed
  double mission_listen_s = 2.0;
  bool skip_mission = false;
};

struct Tally {
  std::uint64_t cases = 0, failures = 0;
  std::vector<std::string> examples;
  void check(bool ok, const std::string& what) {
    ++cases;
    if (!ok) {
      ++failures;
      if (examples.size() < 10) examples.push_back(what);
    }
  }
};

void ptu_cases(Tally& t) {
  const char* ops[] = {"PP", "TP", "PO", "TO", "PS", "TS", "PA", "TA", "PR", "TR", "PN", "PX",
                       "TN", "TX", "PU", "TU", "A",  "H",  "FT", "ED", "CI", "R",  "V"};
  const std::optional<long> args[] = {std::nullopt, 0L, 1L, -1L, 12345L, -99999L, 2147483647L};
  for (const char* op : ops)
    for (auto a : args) {
      std::string cmd = ptu::encode(op, a);
      cmd.pop_back();
      const auto c = ptu::decode_command(cmd);
      t.check(!c.malformed && c.op == op && c.argument == a, "ptu command " + cmd);
    }
  std::vector<std::pair<std::string, ptu::ReplyKind>> replies{
      {"*", ptu::ReplyKind::ok}, {"! Illegal argument", ptu::ReplyKind::error}};
  for (long v : {0L, 7L, -3090L, 123456L})
    replies.emplace_back("* " + std::to_string(v), ptu::ReplyKind::value);
  replies.emplace_back("* 46.2857", ptu::ReplyKind::value);
  for (const auto& [line, kind] : replies) {
    for (const char* term : {"\r\n", "\n", ""}) {
      const auto r = ptu::decode_line(line + term);
      t.check(r.kind == kind && r.limit == ptu::LimitEvent::none, "ptu reply " + line);
    }
    for (const char* notice : {"!P", "!T"}) {
      const auto r = ptu::decode_line(notice + line);
      t.check(r.kind == kind && r.limit != ptu::LimitEvent::none,
              std::string("ptu notice+") + line);
    }
    for (std::size_t i = 0; i < line.size(); ++i) {  // damaged: never a valid reply
      std::string bad = line;
      bad[i] = static_cast<char>(0xA5);
      const auto r = ptu::decode_line(bad);
      t.check(r.kind == ptu::ReplyKind::noise, "ptu damaged reply accepted: " + line);
    }
    for (std::size_t n = 0; n < line.size(); ++n) {  // truncated: no crash, no error invented
      const auto r = ptu::decode_line(line.substr(0, n));
      t.check(n == 0 ? r.kind == ptu::ReplyKind::noise
                     : r.kind != ptu::ReplyKind::error || kind == ptu::ReplyKind::error,
              "ptu truncated reply");
    }
  }
  for (const char* noise : {"", "PTU-D46 emulator ready", "Pan-Tilt Controller v3", "\x01\x02"})
    t.check(ptu::decode_line(noise).kind == ptu::ReplyKind::noise, "ptu noise");
}

void visca_cases(Tally& t) {
  using namespace ldv::drivers::visca;
  auto damaged = [&](const Bytes& good, const std::string& what, auto same) {
    for (std::size_t i = 0; i < good.size(); ++i) {
      Bytes bad = good;
      bad[i] = 0xA5;
      t.check(!same(bad),
              what + " damaged at byte " + std::to_string(i) + " still decodes as valid");
    }
    for (std::size_t n = 0; n < good.size(); ++n) {
      Bytes cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
      t.check(!same(cut), what + " truncated to " + std::to_string(n) + " still decodes as valid");
    }
  };
  for (int addr = 1; addr <= 7; ++addr) {
    for (int pan : {-32768, -2267, -1, 0, 1, 2267, 32767})
      for (int tilt : {-400, 0, 1200}) {
        const Bytes p = encode_pan_tilt_absolute(addr, 0x18, 0x14, pan, tilt);
        const auto c = decode_command(p);
        t.check(c.kind == CommandKind::pan_tilt_absolute && c.address == addr &&
                    c.pan_counts == pan && c.tilt_counts == tilt && c.pan_speed == 0x18 &&
                    c.tilt_speed == 0x14,
                "visca pan/tilt " + hex(p));
        if (addr == 1 && tilt == 0)
          damaged(p, "visca pan/tilt", [&](const Bytes& b) {
            const auto d = decode_command(b);
            return d.kind == CommandKind::pan_tilt_absolute;
          });
      }
    for (int z : {0, 1, 0x4000, 0xFFFF}) {
      const Bytes p = encode_zoom_direct(addr, z);
      const auto c = decode_command(p);
      t.check(c.kind == CommandKind::zoom_direct && c.zoom == z && c.address == addr,
              "visca zoom " + hex(p));
      if (addr == 1 && z == 0x4000)
        damaged(p, "visca zoom",
                [&](const Bytes& b) { return decode_command(b).kind == CommandKind::zoom_direct; });
    }
    t.check(decode_command(encode_pan_tilt_inquiry(addr)).kind == CommandKind::pan_tilt_inquiry,
            "pt inquiry");
    t.check(decode_command(encode_zoom_inquiry(addr)).kind == CommandKind::zoom_inquiry,
            "zoom inquiry");
    t.check(decode_command(encode_version_inquiry(addr)).kind == CommandKind::version_inquiry,
            "version inquiry");
    t.check(decode_command(encode_if_clear(addr)).kind == CommandKind::if_clear, "if clear");
    for (int sock = 0; sock <= 2; ++sock) {
      const auto a = decode_reply(encode_ack(addr, sock));
      t.check(a.kind == ReplyKind::ack && a.address == addr && a.socket == sock, "ack");
      const auto c = decode_reply(encode_completion(addr, sock));
      t.check(c.kind == ReplyKind::completion && c.payload.empty(), "completion");
      for (int code : {0x01, 0x02, 0x03, 0x04, 0x05, 0x41}) {
        const auto e = decode_reply(encode_error(addr, sock, code));
        t.check(e.kind == ReplyKind::error && e.error_code == code, "error reply");
      }
    }
  }
  t.check(decode_command(encode_address_set()).kind == CommandKind::address_set, "address set");
  t.check(decode_reply(encode_address_reply(2)).kind == ReplyKind::address_set, "address reply");
  for (int pan : {-2267, 0, 2267}) {
    const Bytes r = encode_completion(1, 0, encode_pan_tilt_payload(pan, -pan / 2));
    const auto d = decode_reply(r);
    const auto pos = decode_pan_tilt_payload(d.payload);
    t.check(pos && pos->first == pan && pos->second == -pan / 2, "pt inquiry reply");
    damaged(r, "visca pan/tilt reply", [&](const Bytes& b) {
      const auto x = decode_reply(b);
      if (x.kind != ReplyKind::completion) return false;
      const auto q = decode_pan_tilt_payload(x.payload);
      return q.has_value() && *q != *pos;  // a different valid position
    });
  }
  damaged(encode_ack(1, 1), "visca ack", [&](const Bytes& b) {
    const auto x = decode_reply(b);
    return x.kind != ReplyKind::malformed &&
           !(x.kind == ReplyKind::ack && x.address == 1 && x.socket == 1);
  });
  for (std::uint32_t seq : {0u, 1u, 0xFFFFFFFFu}) {
    const Bytes d = encode_ip(kIpInquiry, seq, encode_zoom_inquiry(1));
    auto m = decode_ip(d);
    t.check(m.ok() && m->sequence == seq && m->type == kIpInquiry &&
                m->payload == encode_zoom_inquiry(1),
            "ip round trip");
    for (std::size_t n = 0; n < d.size(); ++n)
      t.check(!decode_ip(Bytes(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(n))).ok(),
              "ip truncated accepted");
  }
}

void polytec_cases(Tally& t) {
  using namespace ldv::drivers::polytec;
  const std::vector<Request> requests{get_dev_info("Controller", "Name"),
                                      get("SignalLevel", "Value"),
                                      set("SensorHead", "StatusUpdate", {}),
                                      get("SensorHead", "Focus"),
                                      get_dev_info("SensorHead", "Focus"),
                                      set("SensorHead", "Focus", {"2581"}),
                                      set("SensorHead", "AutoFocusSpan", {"Full"}),
                                      set("SensorHead", "AutoFocusArea", {"2500", "2700"}),
                                      set("SensorHead", "AutoFocus", {"Search"}),
                                      get("SensorHead", "AutoFocusResult"),
                                      set("SensorHead", "Laser", {"1"}),
                                      set("VeloDec", "Range", {"1mm/s/V"}, 1),
                                      set("Interface", "Echo", {"Off"}),
                                      set("Interface", "Acknowledge", {"On"})};
  for (const auto& r : requests) {
    const std::string line = encode(r);
    auto d = decode_request(line);
    t.check(d.ok() && d->verb == r.verb && d->device == r.device && d->index == r.index &&
                d->property == r.property && d->values == r.values,
            "polytec request " + line);
    t.check(decode_reply(line, line).kind == ReplyKind::echo, "polytec echo");
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
      std::string bad = line;
      bad[i] = static_cast<char>(0xA5);
      t.check(!decode_request(bad).ok(), "polytec damaged request accepted: " + line);
    }
  }
  for (const std::string v : {"2581", "0,3300", "Found", "1mm/s/V", "OFV-5000"}) {
    t.check(decode_reply(v + "\n").kind == ReplyKind::value, "polytec value");
    for (std::size_t i = 0; i < v.size(); ++i) {
      std::string bad = v;
      bad[i] = static_cast<char>(0xA5);
      t.check(decode_reply(bad).kind == ReplyKind::error, "polytec damaged value accepted: " + v);
    }
  }
  t.check(parse_int_pair("0,3300") == std::pair{0, 3300}, "range");
  t.check(!parse_int_pair("0,33x0"), "bad range");
  t.check(parse_velocity_range("50mm/s/V") == 50.0, "velocity range");
  t.check(!parse_velocity_range("50mm/s"), "bad velocity range");
}

// One fault on one device's next reply, then the operation with a read-back.
struct FaultRun {
  std::uint64_t injected = 0, recovered = 0;
  nlohmann::json rows = nlohmann::json::array();
};

Emulator* find_emulator(DeviceRig& rig, const std::string& prefix) {
  for (auto& e : rig.emulators)
    if (e->name().rfind(prefix, 0) == 0) return e.get();
  return nullptr;
}

void run_faults(DeviceRig& rig, int repeats, FaultRun& out) {
  int k = 0;
  for (int rep = 0; rep < repeats; ++rep)
    for (FaultKind kind : kAllFaults) {
      ++k;
      const double pan = 0.01 * k, tilt = -0.005 * k;
      const int step = 2000 + 10 * k;
      struct Case {
        const char* device;
        Emulator* emu;
        std::function<bool(std::string&)> op;
      };
      std::vector<Case> cases{{"ptu", find_emulator(rig, "PTU"),
                               [&](std::string& why) {
                                 Status s = rig.devices.ptu->move_to(pan, tilt);
                                 if (s.ok()) s = rig.devices.ptu->await_motion(30.0);
                                 auto p = rig.devices.ptu->position();
                                 why = !s.ok() ? s.to_string() : !p ? p.status().to_string() : "";
                                 return s.ok() && p && std::abs(p->pan_rad - pan) < 1e-3 &&
                                        std::abs(p->tilt_rad - tilt) < 1e-3;
                               }},
                              {"camera", find_emulator(rig, "VISCA"),
                               [&](std::string& why) {
                                 Status s = rig.devices.camera->move_to(pan, tilt);
                                 auto p = rig.devices.camera->position();
                                 why = !s.ok() ? s.to_string() : !p ? p.status().to_string() : "";
                                 return s.ok() && p && std::abs(p->pan_rad - pan) < 2e-3 &&
                                        std::abs(p->tilt_rad - tilt) < 2e-3;
                               }},
                              {"ldv", find_emulator(rig, "Polytec"), [&](std::string& why) {
                                 Status s = rig.devices.ldv->set_focus_step(step);
                                 auto f = rig.devices.ldv->focus_step();
                                 why = !s.ok() ? s.to_string() : !f ? f.status().to_string() : "";
                                 return s.ok() && f && *f == step;
                               }}};
      for (auto& c : cases) {
        if (!c.emu) continue;
        const auto before = c.emu->faults().injected();
        c.emu->faults().inject_next(kind);
        std::string why;
        const auto t0 = std::chrono::steady_clock::now();
        const bool ok = c.op(why);
        const double real_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const bool fired = c.emu->faults().injected() > before;
        if (fired) ++out.injected;
        if (fired && ok) ++out.recovered;
        out.rows.push_back({{"device", c.device},
                            {"fault", to_string(kind)},
                            {"fired", fired},
                            {"recovered", ok},
                            {"real_s", real_s},
                            {"error", why}});
      }
    }
}

// The same device script on two device sets; returns what it observed.
struct ScriptResult {
  geom::PanTilt ptu;
  PtzPosition cam;
  int level_at_2750 = -1, af_step = -1, af_level = -1;
  double device_time_s = 0;
  cv::Mat frame;
  std::string error;
};

ScriptResult run_script(DeviceSet& d) {
  ScriptResult r;
  const double t0 = d.clock->now_s();
  auto fail = [&](const Status& s) {
    r.error = s.to_string();
    return r;
  };
  if (Status s = d.ptu->move_to(0.05, -0.02); !s.ok()) return fail(s);
  if (Status s = d.ptu->await_motion(30.0); !s.ok()) return fail(s);
  auto p = d.ptu->position();
  if (!p) return fail(p.status());
  r.ptu = *p;
  if (Status s = d.camera->move_to(0.03, 0.0); !s.ok()) return fail(s);
  if (Status s = d.camera->set_zoom(4000); !s.ok()) return fail(s);
  auto c = d.camera->position();
  if (!c) return fail(c.status());
  r.cam = *c;
  auto f = d.camera->grab(2.0);
  if (!f) return fail(f.status());
  r.frame = f->image_bgr.clone();
  if (Status s = d.ldv->set_laser(true); !s.ok()) return fail(s);
  if (Status s = d.ldv->set_focus_step(2750); !s.ok()) return fail(s);
  auto l = d.ldv->signal_level();
  if (!l) return fail(l.status());
  r.level_at_2750 = *l;
  if (Status s = d.ldv->start_autofocus(AutofocusSpan::full); !s.ok()) return fail(s);
  for (int i = 0; i < 200; ++i) {
    auto st = d.ldv->autofocus_status();
    if (!st) return fail(st.status());
    if (st->state != AutofocusState::searching) break;
    d.clock->sleep_for(0.25);
  }
  auto fs = d.ldv->focus_step();
  if (!fs) return fail(fs.status());
  r.af_step = *fs;
  auto al = d.ldv->signal_level();
  if (!al) return fail(al.status());
  r.af_level = *al;
  r.device_time_s = d.clock->now_s() - t0;
  return r;
}

#ifdef LDV_BENCH_DRIVERS_HAS_MISSION
// One seed's mission directly and through the emulated devices.
struct MissionPair {
  std::uint64_t seed = 0;
  std::string error;
  bool same_surface = false;
  double max_distance_difference_m = 0;
  double max_true_distance_difference_m = 0;  // between the two runs' spots, by the truth
  double max_error_vs_truth_m = 0;            // either run's measurement against its own spot
  int pairs = 0;
  nlohmann::json details;
};

std::string chosen_surface(const app::SimMissionResult& r, std::string* label) {
  if (r.report.selections.empty() || r.truth.empty()) return "";
  const auto& sel = r.report.selections.front();
  if (sel.chosen < 0) return "";
  if (label) *label = sel.candidates[std::size_t(sel.chosen)].label;
  const auto& t = r.truth.front();
  return std::size_t(sel.chosen) < t.size() && t[std::size_t(sel.chosen)].hit
             ? t[std::size_t(sel.chosen)].surface
             : "";
}

nlohmann::json mission_summary(const app::SimMissionResult& r) {
  nlohmann::json j;
  std::string label;
  j["status"] = r.report.status.to_string();
  j["chosen_surface"] = chosen_surface(r, &label);
  j["chosen"] = label;
  j["first_detection_s"] = r.report.first_detection_s;
  j["detection_to_listening_s"] = r.report.detection_to_listening_s();
  j["real_s"] = r.real_s;
  j["link"] = r.devices.link_stats;
  nlohmann::json steps = nlohmann::json::object();
  for (const auto& st : r.report.steps)
    if (!steps.contains(st.name)) steps[st.name] = st.end_s - st.start_s;
  j["step_device_s"] = steps;
  nlohmann::json cands = nlohmann::json::array();
  if (!r.report.selections.empty()) {
    const auto& sel = r.report.selections.front();
    for (std::size_t i = 0; i < sel.candidates.size(); ++i) {
      const auto& c = sel.candidates[i];
      const bool t = !r.truth.empty() && i < r.truth.front().size() && r.truth.front()[i].hit;
      cands.push_back({{"label", c.label},
                       {"surface", t ? r.truth.front()[i].surface : ""},
                       {"distance_m", c.distance_m ? nlohmann::json(*c.distance_m) : nullptr},
                       {"true_distance_m", t ? nlohmann::json(r.truth.front()[i].distance_m)
                                             : nlohmann::json(nullptr)},
                       {"focus_step", c.focus_step ? nlohmann::json(*c.focus_step) : nullptr},
                       {"level", c.mean_level},
                       {"pointing_iterations", c.pointing_iterations},
                       {"time_spent_s", c.time_spent_s}});
    }
  }
  j["candidates"] = cands;
  return j;
}

MissionPair compare_missions(const std::string& devices_file, const std::string& scene,
                             std::uint64_t seed, double listen_s) {
  MissionPair out;
  out.seed = seed;
  app::SimMissionConfig c;
  c.scene = scene;
  c.seed = seed;
  c.mission.max_listen_s = listen_s;
  auto direct = app::run_sim_mission(c);
  c.devices_config = devices_file;
  auto emulated = app::run_sim_mission(c);
  if (!direct || !emulated) {
    out.error = !direct ? "direct: " + direct.status().to_string()
                        : "emulated: " + emulated.status().to_string();
    return out;
  }
  const std::string sa = chosen_surface(*direct, nullptr), sb = chosen_surface(*emulated, nullptr);
  out.same_surface = !sa.empty() && sa == sb;
  // Candidates paired by their truth surface (the first measured candidate on each surface in
  // each run; the ranks may order them differently).
  nlohmann::json pairs = nlohmann::json::array();
  if (!direct->report.selections.empty() && !emulated->report.selections.empty()) {
    struct Measured {
      std::string surface;
      const control::MissionCandidate* c;
      double true_m;
    };
    auto measured = [](const app::SimMissionResult& r) {
      std::vector<Measured> v;
      const auto& cs = r.report.selections.front().candidates;
      for (std::size_t i = 0; i < cs.size(); ++i)
        if (cs[i].distance_m && !r.truth.empty() && i < r.truth.front().size() &&
            r.truth.front()[i].hit)
          v.push_back({r.truth.front()[i].surface, &cs[i], r.truth.front()[i].distance_m});
      return v;
    };
    const auto ma = measured(*direct), mb = measured(*emulated);
    std::vector<std::string> done;
    for (const Measured& a : ma) {
      if (std::find(done.begin(), done.end(), a.surface) != done.end()) continue;
      for (const Measured& b : mb)
        if (b.surface == a.surface) {
          const double d = std::abs(*a.c->distance_m - *b.c->distance_m);
          out.max_distance_difference_m = std::max(out.max_distance_difference_m, d);
          out.max_true_distance_difference_m =
              std::max(out.max_true_distance_difference_m, std::abs(a.true_m - b.true_m));
          out.max_error_vs_truth_m =
              std::max({out.max_error_vs_truth_m, std::abs(*a.c->distance_m - a.true_m),
                        std::abs(*b.c->distance_m - b.true_m)});
          ++out.pairs;
          // The truth at each run's own spot: a difference between the runs with both close to
          // their truth means the spots differ (the aim moved), not the measurement.
          pairs.push_back({{"surface", a.surface},
                           {"direct", a.c->label},
                           {"emulated", b.c->label},
                           {"direct_m", *a.c->distance_m},
                           {"emulated_m", *b.c->distance_m},
                           {"direct_true_m", a.true_m},
                           {"emulated_true_m", b.true_m},
                           {"difference_m", d}});
          done.push_back(a.surface);
          break;
        }
    }
  }
  out.details = {
      {"seed", seed},
      {"same_chosen_surface", out.same_surface},
      {"pairs", pairs},
      {"device_time_difference_detection_to_listening_s",
       emulated->report.detection_to_listening_s() - direct->report.detection_to_listening_s()},
      {"direct", mission_summary(*direct)},
      {"emulated", mission_summary(*emulated)}};
  return out;
}
#endif

// The mission comparison over the seeds (the file's seed by default).
void mission_comparison(const Options& o, const DeviceConfig& config, ldv::cli::BenchReport& r,
                        std::ostringstream& text) {
#ifdef LDV_BENCH_DRIVERS_HAS_MISSION
  std::vector<std::uint64_t> seeds = o.mission_seeds;
  if (seeds.empty()) seeds.push_back(config.seed);
  bool all_same = true;
  double max_diff = 0, max_true_diff = 0, max_err = 0;
  int pairs = 0;
  nlohmann::json runs = nlohmann::json::array();
  for (std::uint64_t seed : seeds) {
    const MissionPair m = compare_missions(o.devices, config.scene, seed, o.mission_listen_s);
    if (!m.error.empty()) {
      all_same = false;
      runs.push_back({{"seed", seed}, {"error", m.error}});
      text << "mission seed " << seed << ": " << m.error << "\n";
      continue;
    }
    all_same = all_same && m.same_surface;
    max_diff = std::max(max_diff, m.max_distance_difference_m);
    max_true_diff = std::max(max_true_diff, m.max_true_distance_difference_m);
    max_err = std::max(max_err, m.max_error_vs_truth_m);
    pairs += m.pairs;
    runs.push_back(m.details);
    const auto& d = m.details["direct"];
    const auto& e = m.details["emulated"];
    char b[512];
    std::snprintf(
        b, sizeof b,
        "mission seed %llu: chosen %s (%s) direct, %s (%s) emulated; %d surfaces "
        "measured by both, max distance difference %.3f m; detection to listening "
        "%.2f s direct, %.2f s emulated (device time); real %.1f s vs %.1f s\n",
        static_cast<unsigned long long>(seed), d["chosen"].get<std::string>().c_str(),
        d["chosen_surface"].get<std::string>().c_str(), e["chosen"].get<std::string>().c_str(),
        e["chosen_surface"].get<std::string>().c_str(), m.pairs, m.max_distance_difference_m,
        d["detection_to_listening_s"].get<double>(), e["detection_to_listening_s"].get<double>(),
        d["real_s"].get<double>(), e["real_s"].get<double>());
    text << b;
  }
  r.metric("same_chosen_surface", all_same ? 1.0 : 0.0);
  r.metric("max_distance_difference_m", max_diff);
  r.metric("mission_surfaces_compared", pairs);
  r.metric("max_true_distance_difference_m", max_true_diff);
  r.metric("max_distance_error_vs_truth_m", max_err);
  r.target("same_chosen_surface", "== 1");
  r.details["mission_comparison"] = runs;
#else
  (void)o;
  (void)config;
  r.details["mission_comparison"] =
      "not done: this build has no ldv_sim_mission (ldv_sim + ldv_control)";
  text << "mission comparison: not done (no ldv_sim_mission in this build)\n";
#endif
}

std::string resolve_scene(const std::string& scene) {
  if (scene.empty() || std::filesystem::path(scene).is_absolute() || std::filesystem::exists(scene))
    return scene;
  return std::string(LDV_SOURCE_DIR) + "/" + scene;
}

LDV_REGISTER_COMMAND(
    bench, "drivers",
    "Device protocols: decoder cases, fault recovery, emulated vs direct simulator",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--devices", o->devices, "Emulated device configuration")
          ->check(CLI::ExistingFile);
      sub.add_option("--repeats", o->repeats, "Rounds of every fault kind on every device")
          ->check(CLI::Range(0, 20));
      sub.add_flag("--skip-faults", o->skip_faults, "Only decoders and the script comparison");
      sub.add_option("--mission-seeds", o->mission_seeds,
                     "Seeds of the mission comparison (default: the file's seed)");
      sub.add_option("--mission-listen", o->mission_listen_s,
                     "Device seconds each mission listens before it stops")
          ->check(CLI::PositiveNumber);
      sub.add_flag("--skip-mission", o->skip_mission, "No mission comparison");
      return [o](const ldv::cli::Context& ctx) {
        ldv::cli::BenchReport r;
        r.bench = "drivers";
        std::ostringstream text;
        Tally t;
        ptu_cases(t);
        visca_cases(t);
        polytec_cases(t);
        r.metric("decoder_cases", static_cast<double>(t.cases));
        r.metric("decoder_failures", static_cast<double>(t.failures));
        r.target("decoder_failures", "== 0");
        r.details["decoder_failure_examples"] = t.examples;
        text << "decoders: " << t.cases << " cases, " << t.failures << " failures\n";

        auto config = load_device_config(o->devices);
        if (!config) {
          std::fprintf(stderr, "ldv-bench drivers: %s\n", config.status().to_string().c_str());
          return 1;
        }
        config->scene = resolve_scene(config->scene);
        config->faults.probability = 0.0;  // faults are injected one at a time below
        auto emulated = make_device_rig(*config);
        if (!emulated) {
          std::fprintf(stderr, "ldv-bench drivers: %s\n", emulated.status().to_string().c_str());
          return 1;
        }
        DeviceConfig direct_cfg = *config;
        direct_cfg.ptu.mode = direct_cfg.camera.mode = direct_cfg.ldv.mode = DeviceMode::sim;
        auto direct = make_device_rig(direct_cfg);
        if (!direct) {
          std::fprintf(stderr, "ldv-bench drivers: %s\n", direct.status().to_string().c_str());
          return 1;
        }
        const auto a = run_script((*direct)->devices);
        const auto b = run_script((*emulated)->devices);
        nlohmann::json script = {{"direct_error", a.error}, {"emulated_error", b.error}};
        if (a.error.empty() && b.error.empty()) {
          const double ptu_diff = std::max(std::abs(a.ptu.pan_rad - b.ptu.pan_rad),
                                           std::abs(a.ptu.tilt_rad - b.ptu.tilt_rad));
          const double cam_diff = std::max(std::abs(a.cam.pan_rad - b.cam.pan_rad),
                                           std::abs(a.cam.tilt_rad - b.cam.tilt_rad));
          double frame_diff = -1;
          if (a.frame.size() == b.frame.size() && !a.frame.empty()) {
            cv::Mat diff;
            cv::absdiff(a.frame, b.frame, diff);
            frame_diff = cv::mean(diff)[0];
          }
          r.metric("script_ptu_position_difference_rad", ptu_diff);
          r.metric("script_camera_position_difference_rad", cam_diff);
          r.metric("script_autofocus_step_difference", std::abs(a.af_step - b.af_step));
          r.metric("script_level_difference", std::abs(a.af_level - b.af_level));
          r.metric("script_device_time_difference_s", b.device_time_s - a.device_time_s);
          script.update({{"direct",
                          {{"ptu_pan_rad", a.ptu.pan_rad},
                           {"camera_pan_rad", a.cam.pan_rad},
                           {"level_at_2750", a.level_at_2750},
                           {"autofocus_step", a.af_step},
                           {"autofocus_level", a.af_level},
                           {"device_time_s", a.device_time_s}}},
                         {"emulated",
                          {{"ptu_pan_rad", b.ptu.pan_rad},
                           {"camera_pan_rad", b.cam.pan_rad},
                           {"level_at_2750", b.level_at_2750},
                           {"autofocus_step", b.af_step},
                           {"autofocus_level", b.af_level},
                           {"device_time_s", b.device_time_s}}},
                         {"frame_mean_abs_difference", frame_diff}});
          text << "script: PTU diff " << ptu_diff << " rad, camera diff " << cam_diff
               << " rad (VISCA counts of " << config->camera.model.pan_deg_per_count
               << " deg), autofocus step " << a.af_step << " vs " << b.af_step << ", level "
               << a.af_level << " vs " << b.af_level << ", device time " << a.device_time_s
               << " vs " << b.device_time_s << " s\n";
        } else {
          text << "script failed: direct '" << a.error << "', emulated '" << b.error << "'\n";
        }
        r.details["script"] = script;

        FaultRun fr;
        if (!o->skip_faults) run_faults(**emulated, o->repeats, fr);
        r.metric("faults_injected", static_cast<double>(fr.injected));
        r.metric("faults_recovered", static_cast<double>(fr.recovered));
        r.target("faults_recovered", "== faults_injected");
        r.details["faults"] = fr.rows;
        r.details["link"] = to_string((*emulated)->total_link_stats());
        text << "faults: " << fr.injected << " injected, " << fr.recovered << " recovered; link "
             << to_string((*emulated)->total_link_stats()) << "\n";
        if (!o->skip_mission) {
          // Fresh rigs inside run_sim_mission; the ones above go first (their emulators and the
          // simulator threads would only compete for the CPU).
          emulated->reset();
          direct->reset();
          mission_comparison(*o, *config, r, text);
        }
        r.text = text.str();
        return r.print(ctx);
      };
    });

}  // namespace
#endif
