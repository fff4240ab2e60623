#pragma once
// CPU ray-cast rendering of the PTZ camera's view (640x480 BGR by default): Lambert shading,
// procedural textures, the walking people, the laser spot where the beam truly lands (with a
// focus-dependent size and a seeded speckle pattern of bright blobs, paper Fig. 7) and seeded
// sensor noise. A Renderer caches the static background per view, so frames of a still camera
// cost only the moving parts.
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>

#include "ldv/sim/world.h"

namespace ldv::sim {

struct RenderOptions {
  bool noise = true;      // seeded sensor noise (seed, frame index)
  bool speckle = true;    // spot as speckle blobs; false: a smooth Gaussian spot
  bool draw_spot = true;  // the laser spot (when the laser is on and the spot visible)
  bool draw_people = true;
  std::uint64_t frame_index = 0;  // selects the noise realisation
  // Beam to draw; empty: the world's beam state at view.time_s.
  std::optional<BeamState> beam;
};

// Where and how big the spot is in the image (what the renderer drew).
struct SpotRender {
  bool drawn = false;
  bool visible = false;  // hit point in view and not occluded from the camera
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // projected true hit (with distortion)
  double radius_px = 0;                             // 1/e^2 radius of the envelope
  double spot_diameter_m = 0;                       // on the surface
  double peak = 0;  // envelope peak added to red (0..255 units, before clipping)
  BeamHit hit;
};

// The spot's size follows SIM-LDV's model (ldv_model.h: true_best_focus_step, spot_diameter_m),
// so the picture and the LDV level agree on focus.

class Renderer {
 public:
  explicit Renderer(std::shared_ptr<const World> world);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders view (time view.time_s) into a CV_8UC3 BGR image of the scene's PTZ size.
  cv::Mat render(const CameraView& view, const RenderOptions& options = {});
  // The spot of the last render.
  const SpotRender& last_spot() const;
  // Surface id per pixel (CV_32S; kNoSurface, surface ids, kBoardId, kPersonIdBase + person id)
  // for the same view, as the renderer resolves it (one ray per pixel centre).
  cv::Mat surface_id_map(const CameraView& view, bool include_people = true);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One-off render without caching.
cv::Mat render_frame(std::shared_ptr<const World> world, const CameraView& view,
                     const RenderOptions& options = {});

// Measured rendering speed for benchmarks (SIM-LDV's bench_sim_focus reports
// render_fps_640x480): renders `frames` frames with a walking person, the spot and noise, after
// one warm-up frame, and returns frames per second of the rendering thread's CPU time (one core,
// independent of other load). Still camera: the cached background is reused; moving_camera:
// the camera turns a little every frame, so every frame re-casts the whole view.
double measure_render_fps(std::shared_ptr<const World> world, int frames = 60,
                          bool moving_camera = false);

}  // namespace ldv::sim
