#pragma once
// Where a real PTZ camera's pictures come from: VISCA only moves the head, the video arrives over
// V4L2, RTSP or a file, read here with OpenCV's VideoCapture and stamped on the shared clock.
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "ldv/devices/clock.h"
#include "ldv/devices/ptz_camera.h"

namespace ldv::drivers {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual std::string describe() const = 0;
  virtual Result<CameraFrame> grab(double timeout_s) = 0;
  virtual int width_px() const = 0;
  virtual int height_px() const = 0;
  virtual double frame_period_s() const = 0;
};

// `uri`: a V4L2 device index ("0") or path ("/dev/video0"), an RTSP/HTTP URL, or a video file.
// Frames are converted to BGR 8-bit and stamped with the clock's time when read.
Result<std::unique_ptr<FrameSource>> open_video(const std::string& uri,
                                                std::shared_ptr<Clock> clock);

// Frames from a function (the emulators pass the simulated camera's frames through this).
class CallbackFrameSource final : public FrameSource {
 public:
  using Grab = std::function<Result<CameraFrame>(double timeout_s)>;
  CallbackFrameSource(std::string name, Grab grab, int width_px, int height_px, double period_s)
      : name_(std::move(name)),
        grab_(std::move(grab)),
        width_(width_px),
        height_(height_px),
        period_(period_s) {}
  std::string describe() const override { return name_; }
  Result<CameraFrame> grab(double timeout_s) override { return grab_(timeout_s); }
  int width_px() const override { return width_; }
  int height_px() const override { return height_; }
  double frame_period_s() const override { return period_; }

 private:
  std::string name_;
  Grab grab_;
  int width_, height_;
  double period_;
};

}  // namespace ldv::drivers
