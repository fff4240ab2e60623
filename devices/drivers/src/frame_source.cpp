#include "ldv/drivers/frame_source.h"

#include <cctype>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace ldv::drivers {

namespace {

class OpenCvFrameSource final : public FrameSource {
 public:
  OpenCvFrameSource(std::string uri, cv::VideoCapture cap, std::shared_ptr<Clock> clock)
      : uri_(std::move(uri)), cap_(std::move(cap)), clock_(std::move(clock)) {
    width_ = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_WIDTH));
    height_ = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_HEIGHT));
    const double fps = cap_.get(cv::CAP_PROP_FPS);
    period_ = fps > 0.5 && fps < 1000 ? 1.0 / fps : 1.0 / 30.0;
  }
  std::string describe() const override { return "video " + uri_; }
  Result<CameraFrame> grab(double /*timeout_s*/) override {
    // VideoCapture::read blocks until the next frame (one period) or fails; it has no timeout of
    // its own, so callers must keep it off the UI thread (the engine thread owns the camera).
    std::lock_guard lock(mutex_);
    cv::Mat img;
    if (!cap_.read(img) || img.empty())
      return Status(StatusCode::disconnected,
                    "video " + uri_ + ": no frame (end of stream or device lost)");
    CameraFrame f;
    if (img.type() == CV_8UC3) {
      f.image_bgr = img;
    } else if (img.type() == CV_8UC1) {
      cv::cvtColor(img, f.image_bgr, cv::COLOR_GRAY2BGR);
    } else if (img.type() == CV_8UC4) {
      cv::cvtColor(img, f.image_bgr, cv::COLOR_BGRA2BGR);
    } else {
      img.convertTo(f.image_bgr, CV_8U);
      if (f.image_bgr.channels() != 3)
        return Status(StatusCode::protocol_error, "video " + uri_ + ": unsupported pixel format");
    }
    f.device_time_s = clock_ ? clock_->now_s() : 0.0;
    f.sequence = sequence_++;
    return f;
  }
  int width_px() const override { return width_; }
  int height_px() const override { return height_; }
  double frame_period_s() const override { return period_; }

 private:
  std::string uri_;
  cv::VideoCapture cap_;
  std::shared_ptr<Clock> clock_;
  std::mutex mutex_;
  int width_ = 0, height_ = 0;
  double period_ = 1.0 / 30.0;
  std::uint64_t sequence_ = 0;
};

bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

}  // namespace

Result<std::unique_ptr<FrameSource>> open_video(const std::string& uri,
                                                std::shared_ptr<Clock> clock) {
  if (uri.empty()) return Status(StatusCode::invalid_argument, "video: empty source");
  cv::VideoCapture cap;
  bool opened = false;
  // A number is a V4L2 device (/dev/videoN). Not OpenCV's any-backend open: for an index it also
  // runs libgphoto2's USB camera autodetection (DSLRs, never a PTZ feed), which takes seconds
  // when nothing answers and leaks what it allocates (LeakSanitizer, scripts/test-sanitizers).
  if (all_digits(uri))
    opened = cap.open(std::stoi(uri), cv::CAP_V4L2);
  else
    opened = cap.open(uri);
  if (!opened || !cap.isOpened())
    return Status(StatusCode::disconnected, "video '" + uri + "': VideoCapture could not open it");
  return std::unique_ptr<FrameSource>(
      std::make_unique<OpenCvFrameSource>(uri, std::move(cap), std::move(clock)));
}

}  // namespace ldv::drivers
