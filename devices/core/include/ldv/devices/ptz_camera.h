#pragma once
// A pan-tilt-zoom camera as the engine sees it: frames with device timestamps, and pan/tilt/zoom in
// device terms (angles and the camera's own zoom position; intrinsics come from calibration).
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "ldv/devices/status.h"

namespace ldv {

struct CameraFrame {
  cv::Mat image_bgr;           // CV_8UC3
  double device_time_s = 0.0;  // exposure time on the shared clock
  std::uint64_t sequence = 0;  // increments by one per frame the camera produced
};

struct PtzPosition {
  double pan_rad = 0.0;   // + right (see ldv/geometry/rotation.h)
  double tilt_rad = 0.0;  // + up
  int zoom_position = 0;  // device units; larger is longer focal length
};

struct PtzLimits {
  double pan_min_rad = -3.0, pan_max_rad = 3.0;
  double tilt_min_rad = -1.5, tilt_max_rad = 1.5;
  int zoom_min = 0, zoom_max = 16384;
  int width_px = 640, height_px = 480;
  double frame_period_s = 1.0 / 30.0;
};

class PtzCamera {
 public:
  virtual ~PtzCamera() = default;
  virtual std::string name() const = 0;
  // Waits for the next frame exposed after the call (costs up to one frame period of device time).
  virtual Result<CameraFrame> grab(double timeout_s = 1.0) = 0;
  // Absolute pan/tilt; returns once the head has arrived (or with the error).
  virtual Status move_to(double pan_rad, double tilt_rad) = 0;
  // Zoom direct; returns once the zoom has arrived.
  virtual Status set_zoom(int zoom_position) = 0;
  // Zoom direct without waiting: other devices can move while the lens travels; await_zoom()
  // returns once it has arrived. A camera that cannot report the end of a zoom separately (the
  // default) zooms in start_zoom() and has nothing left to wait for.
  virtual Status start_zoom(int zoom_position) { return set_zoom(zoom_position); }
  virtual Status await_zoom(double timeout_s = 10.0) {
    (void)timeout_s;
    return {};
  }
  virtual Result<PtzPosition> position() = 0;
  virtual Result<PtzLimits> limits() = 0;
};

}  // namespace ldv
