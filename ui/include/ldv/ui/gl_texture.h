#pragma once
// OpenGL textures for the UI thread: created once (again only if the size changes) and updated in
// place with glTexSubImage2D. Only call from the thread that owns the GL context.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace ldv::ui {

class FrameTexture {
 public:
  FrameTexture() = default;
  FrameTexture(const FrameTexture&) = delete;
  FrameTexture& operator=(const FrameTexture&) = delete;
  ~FrameTexture();

  // Uploads an 8-bit BGR (CV_8UC3) or grey (CV_8UC1) frame. Returns false and says why for any
  // other type; the previous picture stays.
  bool upload(const cv::Mat& image, std::string* error);
  void* imgui_id() const;
  int width() const { return width_; }
  int height() const { return height_; }
  bool valid() const { return id_ != 0; }
  std::uint64_t uploads() const { return uploads_; }
  std::uint64_t creations() const { return creations_; }

 private:
  unsigned id_ = 0;
  int width_ = 0, height_ = 0, channels_ = 0;
  std::uint64_t uploads_ = 0, creations_ = 0;
  cv::Mat staging_;  // grey frames are expanded here
};

// A scrolling spectrogram: one column per engine spectrum, written into a ring of columns.
class SpectrogramTexture {
 public:
  SpectrogramTexture(int columns = 256, int rows = 128) : columns_(columns), rows_(rows) {}
  SpectrogramTexture(const SpectrogramTexture&) = delete;
  SpectrogramTexture& operator=(const SpectrogramTexture&) = delete;
  ~SpectrogramTexture();

  // spectrum_db runs from 0 Hz to Nyquist; mapped from [floor_db, ceil_db] onto a colour ramp.
  void add_column(const std::vector<float>& spectrum_db, float floor_db, float ceil_db);
  void* imgui_id() const;
  // Texture coordinates of the oldest (left) and newest (right) column; the texture repeats.
  float u_left() const;
  float u_right() const { return u_left() + 1.0f; }
  bool valid() const { return id_ != 0; }

 private:
  void create();
  int columns_, rows_;
  int next_column_ = 0;
  unsigned id_ = 0;
  std::vector<std::uint8_t> column_rgba_;
};

// Colour ramp for the spectrogram, t in [0, 1] -> dark blue .. yellow.
void spectrogram_colour(float t, std::uint8_t* rgb);

}  // namespace ldv::ui
