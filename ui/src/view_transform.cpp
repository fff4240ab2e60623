#include "ldv/ui/view_transform.h"

#include <algorithm>

namespace ldv::ui {

void ViewTransform::set_canvas(Vec2 origin_px, Vec2 size_px) {
  origin_ = origin_px;
  size_ = {std::max(1.0, size_px.x), std::max(1.0, size_px.y)};
  clamp();
}

void ViewTransform::set_image(int width_px, int height_px) {
  const bool changed = width_px != width_ || height_px != height_;
  width_ = std::max(1, width_px);
  height_ = std::max(1, height_px);
  if (changed) reset();
}

void ViewTransform::set_zoom(double zoom, Vec2 center_img_px) {
  zoom_ = zoom;
  center_ = center_img_px;
  clamp();
}

double ViewTransform::scale() const {
  return zoom_ * std::min(size_.x / width_, size_.y / height_);
}

Vec2 ViewTransform::to_screen(Vec2 img_px) const {
  const double s = scale();
  return {origin_.x + 0.5 * size_.x + (img_px.x - center_.x) * s,
          origin_.y + 0.5 * size_.y + (img_px.y - center_.y) * s};
}

Vec2 ViewTransform::to_image(Vec2 screen_px) const {
  const double s = scale();
  return {center_.x + (screen_px.x - origin_.x - 0.5 * size_.x) / s,
          center_.y + (screen_px.y - origin_.y - 0.5 * size_.y) / s};
}

bool ViewTransform::shows(Vec2 screen_px) const {
  if (screen_px.x < origin_.x || screen_px.y < origin_.y || screen_px.x >= origin_.x + size_.x ||
      screen_px.y >= origin_.y + size_.y)
    return false;
  const Vec2 p = to_image(screen_px);
  return p.x >= 0 && p.y >= 0 && p.x < width_ && p.y < height_;
}

void ViewTransform::zoom_about(Vec2 screen_px, double factor) {
  const Vec2 anchor = to_image(screen_px);
  zoom_ = std::clamp(zoom_ * factor, kMinZoom, kMaxZoom);
  // Choose the centre so that `anchor` maps back to `screen_px`.
  const double s = scale();
  center_ = {anchor.x - (screen_px.x - origin_.x - 0.5 * size_.x) / s,
             anchor.y - (screen_px.y - origin_.y - 0.5 * size_.y) / s};
  clamp();
}

void ViewTransform::pan_by(Vec2 screen_delta_px) {
  const double s = scale();
  center_ = {center_.x - screen_delta_px.x / s, center_.y - screen_delta_px.y / s};
  clamp();
}

void ViewTransform::reset() {
  zoom_ = 1.0;
  center_ = {0.5 * width_, 0.5 * height_};
}

void ViewTransform::clamp() {
  zoom_ = std::clamp(zoom_, kMinZoom, kMaxZoom);
  // Keep the picture covering the canvas where it can; centre it along an axis where it cannot.
  const double s = scale();
  const double half_w = 0.5 * size_.x / s, half_h = 0.5 * size_.y / s;
  center_.x = half_w * 2 >= width_ ? 0.5 * width_ : std::clamp(center_.x, half_w, width_ - half_w);
  center_.y =
      half_h * 2 >= height_ ? 0.5 * height_ : std::clamp(center_.y, half_h, height_ - half_h);
}

}  // namespace ldv::ui
