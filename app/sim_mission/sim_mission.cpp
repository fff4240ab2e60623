#include "sim_mission.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "ldv/devices/clock.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/sim_ldv.h"
#include "ldv/sim/truth.h"
#include "ldv/sim/world.h"
#if __has_include("ldv/calib/calibration_file.h")
#include "ldv/calib/calibration_file.h"
#define LDV_SIM_MISSION_HAS_CALIB 1
#endif
#if __has_include("ldv/drivers/make_devices.h")
#include "ldv/drivers/make_devices.h"
#define LDV_SIM_MISSION_HAS_DRIVERS 1
#endif
#if __has_include("ldv/audio/pipeline.h")
#include "ldv/audio/pipeline.h"
#include "ldv/audio/recorder.h"
#define LDV_SIM_MISSION_HAS_AUDIO 1
#endif

namespace ldv::app {
namespace {

// Truth at a candidate, read while the mission has the PTU on the candidate's spot (the person
// may stand elsewhere later): what the beam hits, the true distance and best step, and the level
// expected at best focus there without speckle (the candidates' ranking is judged on it; the
// mission's reads average a few speckle realisations to estimate the same thing).
CandidateTruth truth_now(const Vibrometer& ldv) {
  CandidateTruth t;
  const auto lt = sim::ldv_truth(ldv);
  if (!lt || !lt->hit.hit) return t;
  t.hit = true;
  t.surface = lt->hit.surface ? lt->hit.surface->name : (lt->hit.person_id >= 0 ? "PERSON" : "?");
  t.distance_m = lt->distance_m;
  t.best_focus_step = lt->best_focus_step;
  t.best_level = lt->best_level;
  t.mean_level_at_best = lt->mean_level_at_best;
  return t;
}

#ifdef LDV_SIM_MISSION_HAS_DRIVERS
std::string describe(const char* mode, const std::string& endpoint) {
  return std::string(mode) + ": " + endpoint;
}

// The devices a configuration file names, the simulator (if any) built on the file's clock with
// its world kept for the calibration and the truth.
Status open_configured_devices(const SimMissionConfig& config,
                               std::shared_ptr<drivers::DeviceRig>& rig,
                               std::shared_ptr<sim::World>& world, MissionDevices& info) {
  auto dc = drivers::load_device_config(config.devices_config);
  if (!dc) return dc.status();
  if (!config.scene_from_devices || dc->scene.empty()) dc->scene = config.scene;
  if (!config.seed_from_devices) dc->seed = config.seed;
  drivers::FactoryHooks hooks;
  hooks.make_sim = [&world](const drivers::DeviceConfig& c,
                            std::shared_ptr<Clock> clock) -> Result<DeviceSet> {
    try {
      return sim::make_sim_devices_from_scene(sim::scene_path(c.scene), clock, c.seed, &world);
    } catch (const std::exception& e) {
      return Status(StatusCode::invalid_argument, c.source + ": scene: " + e.what());
    }
  };
  auto r = drivers::make_device_rig(*dc, hooks);
  if (!r) return r.status();
  rig = *r;
  info.source = config.devices_config;
  info.scene = dc->scene;
  info.seed = dc->seed;
  info.fast_clock = rig->devices.clock->is_fast();
  info.ptu = rig->ptu_driver
                 ? describe(to_string(dc->ptu.mode), rig->ptu_driver->transport_description())
                 : "sim";
  info.camera = rig->camera_driver ? describe(to_string(dc->camera.mode),
                                              rig->camera_driver->transport_description())
                                   : "sim";
  info.ldv = rig->ldv_driver
                 ? describe(to_string(dc->ldv.mode), rig->ldv_driver->transport_description())
                 : "sim";
  info.velocity = to_string(dc->velocity.mode);
  return {};
}
#endif

}  // namespace

Result<SimMissionResult> run_sim_mission(const SimMissionConfig& config) {
  const auto real_t0 = std::chrono::steady_clock::now();
  std::shared_ptr<sim::World> world;
  SimMissionResult out;
  DeviceSet d;
  // The simulated vibrometer whose truth goes in the report: the mission's own LDV when it is
  // simulated, else the one behind the emulator (null for a real LDV: no truth then).
  std::shared_ptr<Vibrometer> truth_ldv;
#ifdef LDV_SIM_MISSION_HAS_DRIVERS
  std::shared_ptr<drivers::DeviceRig> rig;  // drivers, emulators and the simulator behind them
#endif
  if (!config.devices_config.empty()) {
#ifdef LDV_SIM_MISSION_HAS_DRIVERS
    if (Status s = open_configured_devices(config, rig, world, out.devices); !s.ok()) return s;
    d = rig->devices;
    truth_ldv = rig->sim.ldv;
#else
    return Status(StatusCode::not_supported, "built without ldv_drivers: --devices unavailable");
#endif
  } else {
    try {
      d = sim::make_sim_devices_from_scene(sim::scene_path(config.scene), make_clock(true),
                                           config.seed, &world);
    } catch (const std::exception& e) {
      return Status(StatusCode::invalid_argument, std::string("scene: ") + e.what());
    }
    truth_ldv = d.ldv;
    out.devices.scene = config.scene;
    out.devices.seed = config.seed;
  }
  if (!d.complete()) return Status(StatusCode::disconnected, "devices incomplete");
  auto clock = d.clock;
  geom::RigCalibration calib;
  if (config.calibration_path.empty()) {
    if (!world)
      return Status(StatusCode::invalid_argument,
                    "no simulated scene behind these devices: give a calibration file");
    calib = sim::dev_calibration_from_scene(*world);
  } else {
#ifdef LDV_SIM_MISSION_HAS_CALIB
    auto c = calib::load_calibration(config.calibration_path);
    if (!c) return c.status();
    calib = *c;
#else
    return Status(StatusCode::not_supported, "built without ldv_calib: cannot load a calibration");
#endif
  }
  out.calibration_source = calib.source;

  control::MissionHooks hooks;
  if (config.log_to_stderr) {
    hooks.on_log = [&](const std::string& level, const std::string& text) {
      std::fprintf(stderr, "[%8.3f] %s: %s\n", clock->now_s(), level.c_str(), text.c_str());
    };
    hooks.on_phase = [&](const std::string& phase) {
      std::fprintf(stderr, "[%8.3f] phase: %s\n", clock->now_s(), phase.c_str());
    };
  }
#ifdef LDV_SIM_MISSION_HAS_AUDIO
  std::unique_ptr<audio::VoicePipeline> pipeline;
  std::unique_ptr<audio::WavRecorder> recorder;
  std::vector<float> audio_out;
  if (!config.audio_wav_path.empty()) {
    audio::PipelineConfig pc;
    pc.input_rate_hz = static_cast<int>(std::lround(d.velocity->sample_rate_hz()));
    if (auto r = d.ldv->velocity_range(); r) pc.velocity_range_mm_s_per_v = *r;
    pipeline = std::make_unique<audio::VoicePipeline>(pc);
    audio::WavRecorderConfig wc;
    wc.path = config.audio_wav_path;
    wc.sample_rate_hz = pc.output_rate_hz;
    wc.title = "ldv-engine mission";
    auto rec = audio::WavRecorder::open(wc);
    if (!rec) return rec.status();
    recorder = std::move(*rec);
    hooks.on_velocity = [&](const VelocityBlock& b) {
      audio_out.clear();
      pipeline->process(b, audio_out);
      (void)recorder->write(std::span<const float>(audio_out));
    };
  }
#endif
  hooks.on_measured = [&](std::size_t selection, const control::MissionCandidate& c) {
    if (out.truth.size() <= selection) out.truth.resize(selection + 1);
    auto& row = out.truth[selection];
    const std::size_t i = std::size_t(std::stoi(c.label.substr(1))) - 1;
    if (row.size() <= i) row.resize(i + 1);
    if (c.pointed && truth_ldv) row[i] = truth_now(*truth_ldv);
  };
  out.report = control::run_mission(d, calib, config.mission, hooks);
#ifdef LDV_SIM_MISSION_HAS_AUDIO
  if (recorder) {
    out.audio_frames = recorder->frames_written();
    if (Status s = recorder->close(); !s.ok()) return s;
  }
#endif
#ifdef LDV_SIM_MISSION_HAS_DRIVERS
  if (rig) {
    out.devices.link_stats = drivers::to_string(rig->total_link_stats());
    out.devices.faults_injected = rig->faults_injected();
  }
#endif
  out.real_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - real_t0).count();
  out.truth.resize(out.report.selections.size());
  for (std::size_t k = 0; k < out.truth.size(); ++k)
    out.truth[k].resize(out.report.selections[k].candidates.size());
  if (!out.report.selections.empty() && !out.truth.empty()) {
    const auto& row = out.truth.front();
    for (std::size_t i = 0; i < row.size(); ++i)
      if (row[i].hit &&
          (out.truly_best_first < 0 ||
           row[i].mean_level_at_best > row[std::size_t(out.truly_best_first)].mean_level_at_best))
        out.truly_best_first = int(i);
    out.chose_truly_best_first =
        out.truly_best_first >= 0 && out.report.selections.front().chosen == out.truly_best_first;
  }
  return out;
}

nlohmann::json to_json(const SimMissionResult& r) {
  using nlohmann::json;
  json j;
  const auto& rep = r.report;
  j["status"] = rep.status.to_string();
  j["focus"] = rep.focus_strategy;
  j["pointing"] = rep.pointing_method;
  j["calibration"] = r.calibration_source;
  j["devices"] = {{"source", r.devices.source},   {"scene", r.devices.scene},
                  {"seed", r.devices.seed},       {"fast_clock", r.devices.fast_clock},
                  {"ptu", r.devices.ptu},         {"camera", r.devices.camera},
                  {"ldv", r.devices.ldv},         {"velocity", r.devices.velocity},
                  {"link", r.devices.link_stats}, {"faults_injected", r.devices.faults_injected}};
  j["real_s"] = r.real_s;
  j["start_s"] = rep.start_s;
  j["end_s"] = rep.end_s;
  j["first_detection_s"] = rep.first_detection_s;
  j["detection_to_listening_s"] = rep.detection_to_listening_s();
  j["refused_moves"] = rep.refused_moves;
  j["audio_frames"] = r.audio_frames;
  j["truly_best_first"] = r.truly_best_first;
  j["chose_truly_best_first"] = r.chose_truly_best_first;
  json steps = json::array();
  for (const auto& s : rep.steps)
    steps.push_back(
        {{"name", s.name}, {"start_s", s.start_s}, {"duration_s", s.end_s - s.start_s}});
  j["steps"] = steps;
  json sels = json::array();
  for (std::size_t k = 0; k < rep.selections.size(); ++k) {
    const auto& sel = rep.selections[k];
    json js{
        {"started_s", sel.started_s},
        {"listening_s", sel.listening_s},
        {"chosen", sel.chosen >= 0 ? json(sel.candidates[std::size_t(sel.chosen)].label) : json()},
        {"person_centre_px", {sel.person_centre_px.x(), sel.person_centre_px.y()}}};
    json cands = json::array();
    for (std::size_t i = 0; i < sel.candidates.size(); ++i) {
      const auto& c = sel.candidates[i];
      json jc{{"label", c.label},
              {"pixel", {c.aim_px.x(), c.aim_px.y()}},
              {"rank_score", c.rank_score},
              {"pointed", c.pointed},
              {"pointing_iterations", c.pointing_iterations},
              {"pointing_error_px", c.pointing_error_px},
              {"ptu_deg", {c.ptu.pan_rad * 180 / M_PI, c.ptu.tilt_rad * 180 / M_PI}},
              {"distance_m", c.distance_m ? json(*c.distance_m) : json()},
              {"distance_error_m", c.distance_error_m ? json(*c.distance_error_m) : json()},
              {"focus_step", c.focus_step ? json(*c.focus_step) : json()},
              {"level_reads", c.level_reads},
              {"level", c.mean_level},
              {"time_spent_s", c.time_spent_s},
              {"pointing_time_s", c.pointing_time_s},
              {"focus_time_s", c.focus_time_s},
              {"read_time_s", c.read_time_s},
              {"note", c.note}};
      if (k < r.truth.size() && i < r.truth[k].size() && r.truth[k][i].hit) {
        const auto& t = r.truth[k][i];
        jc["truth"] = {{"surface", t.surface},
                       {"distance_m", t.distance_m},
                       {"best_focus_step", t.best_focus_step},
                       {"best_level", t.best_level},
                       {"mean_level_at_best", t.mean_level_at_best}};
      }
      cands.push_back(jc);
    }
    js["candidates"] = cands;
    sels.push_back(js);
  }
  j["selections"] = sels;
  return j;
}

std::string table4_markdown(const SimMissionResult& r) {
  std::ostringstream s;
  char b[256];
  s << "# Mission report (Table 4 layout)\n\n"
    << "Focus: " << r.report.focus_strategy << ", pointing: " << r.report.pointing_method
    << ", calibration: " << r.calibration_source << ". Status: " << r.report.status.to_string()
    << ".\n\n";
  if (r.devices.source != "simulator")
    s << "Devices: " << r.devices.source << " (PTU " << r.devices.ptu << "; camera "
      << r.devices.camera << "; LDV " << r.devices.ldv << "; velocity " << r.devices.velocity
      << "), simulated world " << r.devices.scene << " seed " << r.devices.seed
      << ". Link: " << r.devices.link_stats << ".\n\n";
  std::snprintf(b, sizeof b, "Device time from first person detection to listening: %.2f s.\n\n",
                r.report.detection_to_listening_s());
  s << b;
  for (std::size_t k = 0; k < r.report.selections.size(); ++k) {
    const auto& sel = r.report.selections[k];
    s << "## Selection " << k + 1 << (k ? " (re-selection)" : "") << "\n\n"
      << "| Label | Surface (truth) | Dist | +- | Step | Level | GT dist | GT step | GT level | "
         "time s |\n|---|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < sel.candidates.size(); ++i) {
      const auto& c = sel.candidates[i];
      const CandidateTruth t =
          k < r.truth.size() && i < r.truth[k].size() ? r.truth[k][i] : CandidateTruth{};
      s << "| " << c.label << (int(i) == sel.chosen ? " (chosen)" : "") << " | "
        << (t.hit ? t.surface : "-") << " | ";
      if (c.distance_m)
        std::snprintf(b, sizeof b, "%.2f | %.2f | ", *c.distance_m, c.distance_error_m.value_or(0));
      else
        std::snprintf(b, sizeof b, "- | - | ");
      s << b;
      s << (c.focus_step ? std::to_string(*c.focus_step) : "-") << " | ";
      if (c.focus_step)
        std::snprintf(b, sizeof b, "%.0f | ", c.mean_level);
      else
        std::snprintf(b, sizeof b, "- | ");
      s << b;
      if (t.hit)
        std::snprintf(b, sizeof b, "%.2f | %.0f | %.1f | ", t.distance_m, t.best_focus_step,
                      t.mean_level_at_best);
      else
        std::snprintf(b, sizeof b, "- | - | - | ");
      s << b;
      std::snprintf(b, sizeof b, "%.2f |\n", c.time_spent_s);
      s << b;
    }
    s << "\n";
  }
  return s.str();
}

}  // namespace ldv::app
