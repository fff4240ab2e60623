#pragma once
// Maps between full camera-image pixels and screen pixels of the live view, with the view's own
// zoom and pan. Commands always carry image pixels; only drawing and clicks use screen pixels.
// Pure arithmetic (no ImGui), so the GUI test's checker uses the very same mapping.

namespace ldv::ui {

struct Vec2 {
  double x = 0, y = 0;
};

class ViewTransform {
 public:
  // canvas: screen rectangle of the view; image: size of the camera frame in pixels.
  void set_canvas(Vec2 origin_px, Vec2 size_px);
  void set_image(int width_px, int height_px);
  // zoom 1 fits the whole image in the canvas; the centre is the image point shown mid-canvas.
  void set_zoom(double zoom, Vec2 center_img_px);

  Vec2 to_screen(Vec2 img_px) const;
  Vec2 to_image(Vec2 screen_px) const;
  // True if the screen point is on the displayed part of the image (and inside the canvas).
  bool shows(Vec2 screen_px) const;

  // Zoom by `factor` keeping the image point under `screen_px` where it is on screen.
  void zoom_about(Vec2 screen_px, double factor);
  // Moves the picture by a screen-pixel delta (drag).
  void pan_by(Vec2 screen_delta_px);
  void reset();

  double zoom() const { return zoom_; }
  Vec2 center() const { return center_; }
  Vec2 canvas_origin() const { return origin_; }
  Vec2 canvas_size() const { return size_; }
  int image_width() const { return width_; }
  int image_height() const { return height_; }
  // Screen pixels per image pixel.
  double scale() const;

  static constexpr double kMinZoom = 1.0, kMaxZoom = 16.0;

 private:
  void clamp();
  Vec2 origin_, size_{1, 1}, center_{0.5, 0.5};
  int width_ = 1, height_ = 1;
  double zoom_ = 1.0;
};

}  // namespace ldv::ui
