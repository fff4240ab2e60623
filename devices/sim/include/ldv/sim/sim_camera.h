#pragma once
// The simulated PTZ camera (Sony EVI-like): frames every frame period of device time, rendered
// by the World's renderer at the head's current pan/tilt/zoom; pan/tilt and zoom moves cost their
// travel time plus a serial round trip; position() reads back device terms (angles, zoom
// position), never intrinsics.
#include <cstdint>
#include <memory>

#include "ldv/devices/clock.h"
#include "ldv/devices/ptz_camera.h"
#include "ldv/sim/render.h"
#include "ldv/sim/world.h"

namespace ldv::sim {

class SimPtzCamera final : public PtzCamera {
 public:
  SimPtzCamera(std::shared_ptr<World> world, std::shared_ptr<Clock> clock, std::uint64_t seed);
  ~SimPtzCamera() override;

  std::string name() const override { return "simulated PTZ camera"; }
  Result<CameraFrame> grab(double timeout_s = 1.0) override;
  Status move_to(double pan_rad, double tilt_rad) override;
  Status set_zoom(int zoom_position) override;
  Status start_zoom(int zoom_position) override;
  Status await_zoom(double timeout_s = 10.0) override;
  Result<PtzPosition> position() override;
  Result<PtzLimits> limits() override;

  // Not part of the interface (tests, truth): the view of the last grabbed frame.
  CameraView last_view() const;
  const SpotRender& last_spot() const;
  void set_render_options(const RenderOptions& options);

 private:
  std::shared_ptr<World> world_;
  std::shared_ptr<Clock> clock_;
  std::uint64_t seed_;
  PtzParams params_;
  std::mutex mutex_;
  std::unique_ptr<Renderer> renderer_;
  RenderOptions options_;
  CameraView view_;
  CameraView last_view_;
  std::uint64_t sequence_ = 0;
  double last_frame_time_s_ = -1.0;
  // The zoom in travel (start_zoom): from zoom_from_ at zoom_start_s_ to view_.zoom_position's
  // target zoom_to_ at zoom_end_s_, linear in zoom position like set_zoom's travel time.
  int zoom_from_ = 0, zoom_to_ = 0;
  double zoom_start_s_ = 0.0, zoom_end_s_ = -1.0;
  void update_zoom_locked(double now_s);
};

}  // namespace ldv::sim
