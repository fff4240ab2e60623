// ldv-engine render: one simulated PTZ frame of a scene at given camera and PTU angles (degrees),
// written as an image. A development and documentation tool: it reads the simulator directly.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "cli/registry.h"
#if __has_include("ldv/sim/render.h")
#include <opencv2/imgcodecs.hpp>

#include "ldv/geometry/focus_law.h"
#include "ldv/geometry/pointing.h"
#include "ldv/sim/render.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/world.h"
#if __has_include("ldv/sim/ldv_model.h")
#include "ldv/sim/ldv_model.h"
#define LDV_RENDER_HAS_LDV_MODEL 1
#endif

namespace {

struct Options {
  std::string scene = "corridor";
  double pan_deg = 0, tilt_deg = 0;
  int zoom = 0;
  double ptu_pan_deg = 0, ptu_tilt_deg = 0;
  double time_s = 0;
  int focus_step = -1;  // -1: the true best step at the hit distance
  bool look_at_spot = false;
  bool no_noise = false, no_speckle = false, no_laser = false;
  std::uint64_t seed = 1;
  std::string out = "frame.png";
};

// The true best focus step at a distance (the simulator's law when the LDV model is built).
int best_focus_step(const ldv::sim::World& world, double distance_m) {
#ifdef LDV_RENDER_HAS_LDV_MODEL
  const auto params = ldv::sim::LevelModelParams::from_scene(world.scene());
  return int(std::lround(ldv::sim::true_best_focus_step(distance_m, params.focus_table)));
#else
  (void)world;
  return int(std::lround(ldv::geom::FocusLaw{}.step_for_distance(distance_m)));
#endif
}

LDV_REGISTER_COMMAND(
    engine, "render", "Render one simulated PTZ frame of a scene to an image file",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--scene", o->scene, "Scene file, or a name in assets/scenes/");
      sub.add_option("--pan", o->pan_deg, "Camera pan (deg, + right)");
      sub.add_option("--tilt", o->tilt_deg, "Camera tilt (deg, + up)");
      sub.add_option("--zoom", o->zoom, "Camera zoom position (0..16384)")
          ->check(CLI::Range(0, 16384));
      sub.add_option("--ptu-pan", o->ptu_pan_deg, "PTU pan (deg)");
      sub.add_option("--ptu-tilt", o->ptu_tilt_deg, "PTU tilt (deg)");
      sub.add_option("--time", o->time_s, "Scene time (s): where the people are")
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--focus", o->focus_step, "LDV focus step (default: true best focus)");
      sub.add_flag("--look-at-spot", o->look_at_spot, "Turn the camera to centre the laser spot");
      sub.add_flag("--no-noise", o->no_noise, "No sensor noise");
      sub.add_flag("--no-speckle", o->no_speckle, "Smooth spot without speckle");
      sub.add_flag("--no-laser", o->no_laser, "Laser off");
      sub.add_option("--seed", o->seed, "World seed");
      sub.add_option("--out", o->out, "Output image (png, jpg)");
      return [o](const ldv::cli::Context& ctx) -> int {
        using ldv::geom::deg_to_rad;
        std::shared_ptr<ldv::sim::World> world;
        try {
          world = std::make_shared<ldv::sim::World>(
              ldv::sim::load_scene(ldv::sim::scene_path(o->scene)), o->seed);
        } catch (const ldv::sim::SceneError& e) {
          std::fprintf(stderr, "render: %s\n", e.what());
          return 1;
        }
        const double ptu_pan = deg_to_rad(o->ptu_pan_deg), ptu_tilt = deg_to_rad(o->ptu_tilt_deg);
        const ldv::sim::BeamHit hit = world->trace_beam(ptu_pan, ptu_tilt, o->time_s);
        int focus = o->focus_step;
        if (focus < 0) {
          focus = hit.hit ? best_focus_step(*world, hit.distance_m) : 2900;
        }
        world->set_beam_state(ptu_pan, ptu_tilt, !o->no_laser, focus, o->time_s);
        ldv::sim::CameraView view{deg_to_rad(o->pan_deg), deg_to_rad(o->tilt_deg), o->zoom,
                                  o->time_s};
        if (o->look_at_spot && hit.hit) {
          const auto& rig = world->rig_extrinsics();
          const Eigen::Vector3d p_ldv = world->world_from_ldv().inverse() * hit.point_world;
          const Eigen::Vector3d dir = (p_ldv - rig.camera_t_in_ldv_m).normalized();
          const auto pt = ldv::geom::solve_pan_tilt_for_vector(
              rig.camera_r0, Eigen::Vector3d::UnitZ(), dir, {view.pan_rad, view.tilt_rad});
          if (pt) {
            view.pan_rad = pt->pan_rad;
            view.tilt_rad = pt->tilt_rad;
          }
        }
        ldv::sim::RenderOptions ro;
        ro.noise = !o->no_noise;
        ro.speckle = !o->no_speckle;
        ldv::sim::Renderer renderer(world);
        const cv::Mat img = renderer.render(view, ro);
        if (!cv::imwrite(o->out, img)) {
          std::fprintf(stderr, "render: cannot write %s\n", o->out.c_str());
          return 1;
        }
        const auto& spot = renderer.last_spot();
        nlohmann::json j = {{"out", o->out},
                            {"camera_pan_deg", ldv::geom::rad_to_deg(view.pan_rad)},
                            {"camera_tilt_deg", ldv::geom::rad_to_deg(view.tilt_rad)},
                            {"zoom", view.zoom_position},
                            {"focus_step", focus},
                            {"beam_hit", hit.hit},
                            {"surface_id", hit.surface_id},
                            {"person_id", hit.person_id},
                            {"distance_m", hit.distance_m},
                            {"spot_visible", spot.visible},
                            {"spot_pixel", {spot.pixel.x(), spot.pixel.y()}},
                            {"spot_radius_px", spot.radius_px}};
        if (ctx.json)
          std::printf("%s\n", j.dump().c_str());
        else
          std::printf("wrote %s: beam %s surface %d at %.3f m, spot %s at (%.2f, %.2f) r=%.2f px\n",
                      o->out.c_str(), hit.hit ? "hits" : "misses", hit.surface_id, hit.distance_m,
                      spot.visible ? "visible" : "not visible", spot.pixel.x(), spot.pixel.y(),
                      spot.radius_px);
        return 0;
      };
    });

}  // namespace
#endif
