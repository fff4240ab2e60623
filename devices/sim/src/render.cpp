// PTZ view rendering (skeleton: flat sky until the ray caster lands).
#include "ldv/sim/render.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "ldv/geometry/focus_law.h"

namespace ldv::sim {

struct Renderer::Impl {
  std::shared_ptr<const World> world;
  SpotRender spot;
};

Renderer::Renderer(std::shared_ptr<const World> world) : impl_(std::make_unique<Impl>()) {
  impl_->world = std::move(world);
}
Renderer::~Renderer() = default;

cv::Mat Renderer::render(const CameraView&, const RenderOptions&) {
  const Scene& s = impl_->world->scene();
  return cv::Mat(s.ptz.height_px, s.ptz.width_px, CV_8UC3, cv::Scalar(20, 20, 20));
}

const SpotRender& Renderer::last_spot() const {
  return impl_->spot;
}

cv::Mat Renderer::surface_id_map(const CameraView&, bool) {
  const Scene& s = impl_->world->scene();
  return cv::Mat(s.ptz.height_px, s.ptz.width_px, CV_32S, cv::Scalar(kNoSurface));
}

cv::Mat render_frame(std::shared_ptr<const World> world, const CameraView& view,
                     const RenderOptions& options) {
  Renderer r(std::move(world));
  return r.render(view, options);
}

double measure_render_fps(std::shared_ptr<const World> world, int frames) {
  Renderer r(world);
  CameraView view;
  (void)r.render(view);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) {
    view.time_s = i / 30.0;
    RenderOptions o;
    o.frame_index = std::uint64_t(i);
    (void)r.render(view, o);
  }
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return frames / std::max(dt, 1e-9);
}

}  // namespace ldv::sim
