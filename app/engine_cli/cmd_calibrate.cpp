// ldv-engine calibrate: the calibration wizard run headless on the simulator, in fast device time,
// exactly as an operator would run it (ldv/calib/procedure.h); a script plays the operator's hand
// actions (ldv/calib/sim_operator.h: places the board, aims the camera, clicks targets). Writes the
// calibration file that the engine and the workstation load (ldv/calib/calibration_file.h).
#include <cstdio>
#include <memory>
#include <string>

#include "cli/registry.h"
#if __has_include("ldv/sim/world.h") && __has_include("ldv/calib/procedure.h")
#include <chrono>
#include <ctime>
#include <filesystem>

#include "ldv/calib/calibration_file.h"
#include "ldv/calib/procedure.h"
#include "ldv/calib/sim_operator.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/world.h"

namespace {

struct Options {
  std::string scene = "lab";
  std::string out = "calib.yaml";
  std::uint64_t seed = 1;
  int views_per_zoom = 4;
  int boards = 6;
  int spots_per_side = 5;
  int focus_targets = 6;
  int plane_grid = 6;
};

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

int run(const Options& o, const ldv::cli::Context& ctx) {
  using namespace ldv;
  std::shared_ptr<sim::World> world;
  try {
    world = std::make_shared<sim::World>(sim::load_scene(sim::scene_path(o.scene)), o.seed);
  } catch (const sim::SceneError& e) {
    std::fprintf(stderr, "calibrate: %s\n", e.what());
    return 1;
  }
  if (world->scene().name != "lab") {
    std::fprintf(stderr,
                 "calibrate: scene '%s': the scripted operator knows only the lab (its board "
                 "placements, targets, whiteboard and rig drawing); use assets/scenes/lab.json\n",
                 world->scene().name.c_str());
    return 1;
  }
  auto clock = std::make_shared<FastClock>();
  DeviceSet devices = sim::make_sim_devices(world, clock, o.seed);
  calib::sim_harness::SimOperator op(world);
  op.plane_grid = o.plane_grid;
  calib::ProcedureOptions po;
  po.wizard = calib::sim_harness::lab_wizard_config(*world, o.seed);
  po.views_per_zoom = o.views_per_zoom;
  po.boards = o.boards;
  po.spots_per_side = o.spots_per_side;
  po.focus_targets = o.focus_targets;
  const auto wall0 = std::chrono::steady_clock::now();
  calib::ProcedureResult r = calib::run_calibration(devices, op, po);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (!ctx.json)
    for (const auto& line : r.log) std::printf("%s\n", line.c_str());
  if (!r.status.ok()) {
    std::fprintf(stderr, "calibrate: %s (wizard step: %s)\n", r.status.to_string().c_str(),
                 calib::to_string(r.wizard.step()));
    return 1;
  }
  calib::CalibrationMetadata meta;
  meta.camera_name = devices.camera->name();
  meta.ptu_name = devices.ptu->name();
  meta.ldv_name = devices.ldv->name();
  meta.created_utc = utc_now();
  const auto& j = *r.wizard.joint();
  char notes[512];
  std::snprintf(notes, sizeof notes,
                "ldv-engine calibrate on %s (seed %llu): %zu spots, joint rms %.3f px "
                "(four-step %.3f px); focus fit max %.1f steps; plane fit %.2f mm",
                world->scene().name.c_str(), static_cast<unsigned long long>(o.seed),
                r.wizard.spots().size(), j.residuals.rms_px, r.wizard.baseline()->residuals.rms_px,
                r.wizard.focus()->max_abs_steps, 1e3 * r.wizard.plane()->mean_abs_error_m);
  meta.notes = notes;
  if (Status s = r.wizard.save(o.out, meta); !s.ok()) {
    std::fprintf(stderr, "calibrate: %s\n", s.to_string().c_str());
    return 1;
  }
  nlohmann::json out{{"file", o.out},
                     {"scene", world->scene().name},
                     {"seed", o.seed},
                     {"device_time_s", r.device_time_s},
                     {"wall_time_s", wall_s},
                     {"spots", r.wizard.spots().size()},
                     {"spots_tried", r.spots_tried},
                     {"spots_missed", r.spots_missed},
                     {"spots_off_board", r.spots_off_board},
                     {"intrinsics_views_missed", r.intrinsics_views_missed},
                     {"joint_rms_px", j.residuals.rms_px},
                     {"baseline_rms_px", r.wizard.baseline()->residuals.rms_px},
                     {"focus_a", r.wizard.focus()->law.a},
                     {"focus_b", r.wizard.focus()->law.b},
                     {"focus_max_residual_steps", r.wizard.focus()->max_abs_steps},
                     {"plane_fit_error_mm", 1e3 * r.wizard.plane()->mean_abs_error_m},
                     {"plane_points", r.plane_points.size()}};
  nlohmann::json zooms = nlohmann::json::array();
  for (const auto& e : r.wizard.calibration().intrinsics.entries())
    zooms.push_back({{"zoom", e.zoom_position},
                     {"fx_px", e.intrinsics.fx_px},
                     {"rms_px", e.reprojection_rms_px}});
  out["intrinsics"] = zooms;
  if (j.uncertainty.valid) {
    out["joint_sigma"] = {{"camera_r0_mrad", 1e3 * j.uncertainty.camera_r0_rad.norm()},
                          {"camera_t_mm", 1e3 * j.uncertainty.camera_t_m.norm()},
                          {"ptu_r0_mrad", 1e3 * j.uncertainty.ptu_r0_rad.norm()},
                          {"ptu_t_mm", 1e3 * j.uncertainty.ptu_t_m.norm()},
                          {"mirror_normal_mrad", 1e3 * j.uncertainty.mirror_normal_rad.norm()},
                          {"mirror_offset_mm", 1e3 * j.uncertainty.mirror_offset_m}};
  }
  if (ctx.json) {
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf("wrote %s: %zu zooms, %zu spots, %.0f s of device time (%.1f s wall)\n",
                o.out.c_str(), zooms.size(), r.wizard.spots().size(), r.device_time_s, wall_s);
  }
  return 0;
}

LDV_REGISTER_COMMAND(
    engine, "calibrate",
    "Run the calibration wizard headless on the simulator and write the calibration file",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--scene", o->scene, "Scene file, or a name in assets/scenes/ (lab)");
      sub.add_option("--out", o->out, "Calibration file to write (YAML)");
      sub.add_option("--seed", o->seed, "Simulator seed");
      sub.add_option("--views", o->views_per_zoom, "Board views per zoom")->check(CLI::Range(3, 7));
      sub.add_option("--boards", o->boards, "Board placements for the extrinsics")
          ->check(CLI::Range(1, 6));
      sub.add_option("--spots", o->spots_per_side, "Laser spots per board side")
          ->check(CLI::Range(2, 10));
      sub.add_option("--focus-targets", o->focus_targets, "Distances for the focus curve")
          ->check(CLI::Range(2, 8));
      sub.add_option("--plane-grid", o->plane_grid, "Plane clicks per side")
          ->check(CLI::Range(3, 12));
      return [o](const ldv::cli::Context& ctx) { return run(*o, ctx); };
    });

}  // namespace
#endif
