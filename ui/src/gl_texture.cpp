#include "ldv/ui/gl_texture.h"

#include <GL/gl.h>

#include <algorithm>
#include <cstdint>
#include <opencv2/imgproc.hpp>

#ifndef GL_BGR
#define GL_BGR 0x80E0
#endif
#ifndef GL_CLAMP_TO_EDGE
#define GL_CLAMP_TO_EDGE 0x812F
#endif

namespace ldv::ui {

FrameTexture::~FrameTexture() {
  if (id_ != 0) glDeleteTextures(1, &id_);
}

void* FrameTexture::imgui_id() const {
  return reinterpret_cast<void*>(static_cast<std::uintptr_t>(id_));
}

bool FrameTexture::upload(const cv::Mat& image, std::string* error) {
  if (image.empty()) return false;
  if (image.depth() != CV_8U || (image.channels() != 3 && image.channels() != 1)) {
    if (error) *error = "camera frame has unsupported type " + cv::typeToString(image.type());
    return false;
  }
  const cv::Mat* src = &image;
  if (image.channels() == 1) {
    cv::cvtColor(image, staging_, cv::COLOR_GRAY2BGR);
    src = &staging_;
  }
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(src->step[0] / src->elemSize()));
  if (id_ == 0 || src->cols != width_ || src->rows != height_) {
    // First frame or the camera changed resolution: (re)create the storage once.
    if (id_ == 0) glGenTextures(1, &id_);
    glBindTexture(GL_TEXTURE_2D, id_);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);  // zoomed pixels stay crisp
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, src->cols, src->rows, 0, GL_BGR, GL_UNSIGNED_BYTE,
                 src->data);
    width_ = src->cols;
    height_ = src->rows;
    ++creations_;
  } else {
    glBindTexture(GL_TEXTURE_2D, id_);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, width_, height_, GL_BGR, GL_UNSIGNED_BYTE, src->data);
  }
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  channels_ = 3;
  ++uploads_;
  return true;
}

SpectrogramTexture::~SpectrogramTexture() {
  if (id_ != 0) glDeleteTextures(1, &id_);
}

void* SpectrogramTexture::imgui_id() const {
  return reinterpret_cast<void*>(static_cast<std::uintptr_t>(id_));
}

float SpectrogramTexture::u_left() const {
  return static_cast<float>(next_column_) / static_cast<float>(columns_);
}

void SpectrogramTexture::create() {
  std::vector<std::uint8_t> black(static_cast<std::size_t>(columns_) * rows_ * 4, 0);
  for (std::size_t i = 3; i < black.size(); i += 4) black[i] = 255;
  glGenTextures(1, &id_);
  glBindTexture(GL_TEXTURE_2D, id_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);  // scrolls by moving u
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, columns_, rows_, 0, GL_RGBA, GL_UNSIGNED_BYTE,
               black.data());
}

void spectrogram_colour(float t, std::uint8_t* rgb) {
  t = std::clamp(t, 0.0f, 1.0f);
  // Piecewise ramp: black -> blue -> magenta -> orange -> yellow.
  constexpr float kStops[5][3] = {
      {0, 0, 0}, {20, 20, 140}, {170, 30, 130}, {250, 130, 20}, {255, 250, 150}};
  const float x = t * 4.0f;
  const int i = std::min(3, static_cast<int>(x));
  const float f = x - static_cast<float>(i);
  for (int c = 0; c < 3; ++c)
    rgb[c] = static_cast<std::uint8_t>(kStops[i][c] + f * (kStops[i + 1][c] - kStops[i][c]));
}

void SpectrogramTexture::add_column(const std::vector<float>& spectrum_db, float floor_db,
                                    float ceil_db) {
  if (spectrum_db.empty()) return;
  if (id_ == 0) create();
  column_rgba_.resize(static_cast<std::size_t>(rows_) * 4);
  const float span = std::max(1e-3f, ceil_db - floor_db);
  for (int r = 0; r < rows_; ++r) {
    // Row 0 is the top of the picture: the highest frequency.
    const double f = static_cast<double>(rows_ - 1 - r) / std::max(1, rows_ - 1);
    const auto bin =
        std::min(spectrum_db.size() - 1,
                 static_cast<std::size_t>(f * static_cast<double>(spectrum_db.size())));
    std::uint8_t* px = &column_rgba_[static_cast<std::size_t>(r) * 4];
    spectrogram_colour((spectrum_db[bin] - floor_db) / span, px);
    px[3] = 255;
  }
  glBindTexture(GL_TEXTURE_2D, id_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexSubImage2D(GL_TEXTURE_2D, 0, next_column_, 0, 1, rows_, GL_RGBA, GL_UNSIGNED_BYTE,
                  column_rgba_.data());
  next_column_ = (next_column_ + 1) % columns_;
}

}  // namespace ldv::ui
