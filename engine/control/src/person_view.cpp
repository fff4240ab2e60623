#include "ldv/control/person_view.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace ldv::control {

namespace {
// A box cut by a border where it was seen stays cut in any view made from it.
void keep_cuts(PersonView& p, const PersonView& from) {
  p.cut_top |= from.cut_top;
  p.cut_bottom |= from.cut_bottom;
  p.cut_left |= from.cut_left;
  p.cut_right |= from.cut_right;
}

// The height the far bound comes from: the box's, or a smaller one seen of them before it grew.
int far_height_px(const PersonView& p) {
  return p.far_bound_height_px > 0 ? std::min(p.far_bound_height_px, p.box.height) : p.box.height;
}
}  // namespace

PersonView person_view(const cv::Rect& box, const CameraPose& camera) {
  const int margin = 2;  // pixels from the border that count as touching it
  PersonView p{box, camera};
  p.cut_left = box.x <= margin;
  p.cut_top = box.y <= margin;
  p.cut_right = box.br().x >= camera.intrinsics.width_px - margin;
  p.cut_bottom = box.br().y >= camera.intrinsics.height_px - margin;
  return p;
}

PersonView map_person(const PersonView& before, const CameraPose& now_cam) {
  const geom::Intrinsics& a = before.camera.intrinsics;
  const geom::Intrinsics& b = now_cam.intrinsics;
  auto map = [&](double u, double v) {
    const double ax = std::atan((u - a.cx_px) / a.fx_px) + before.camera.pan_rad - now_cam.pan_rad;
    const double ay =
        std::atan((v - a.cy_px) / a.fy_px) - before.camera.tilt_rad + now_cam.tilt_rad;
    return cv::Point2d(b.cx_px + b.fx_px * std::tan(ax), b.cy_px + b.fy_px * std::tan(ay));
  };
  const cv::Point2d tl = map(before.box.x, before.box.y);
  const cv::Point2d br = map(before.box.x + before.box.width, before.box.y + before.box.height);
  PersonView p = person_view(cv::Rect(cv::Point(int(std::floor(tl.x)), int(std::floor(tl.y))),
                                      cv::Point(int(std::ceil(br.x)), int(std::ceil(br.y)))),
                             now_cam);
  // Cut in the view it was seen in: still cut, wherever the border falls in this one.
  keep_cuts(p, before);
  return p;
}

cv::Rect at_least_size_of(const cv::Rect& box, const cv::Rect& known, const cv::Size& image) {
  auto span = [](int lo, int len, int known_len) {
    return len >= known_len ? std::pair{lo, lo + len}
                            : std::pair{lo + len - known_len, lo + known_len};
  };
  const auto [x0, x1] = span(box.x, box.width, known.width);
  const auto [y0, y1] = span(box.y, box.height, known.height);
  return cv::Rect(cv::Point(x0, y0), cv::Point(x1, y1)) & cv::Rect(cv::Point(0, 0), image);
}

PersonView no_smaller_than(const PersonView& now, const PersonView& known) {
  const geom::Intrinsics& k = now.camera.intrinsics;
  const cv::Rect box = at_least_size_of(now.box, map_person(known, now.camera).box,
                                        cv::Size(k.width_px, k.height_px));
  PersonView p = person_view(box, now.camera);
  keep_cuts(p, now);
  return p;
}

PersonView grown_person(const PersonView& seen, const cv::Rect& box) {
  PersonView p = person_view(box, seen.camera);
  keep_cuts(p, seen);
  p.far_bound_height_px = far_height_px(seen);
  return p;
}

KeepOutZone person_zone(const PersonView& p) {
  // Keep-out box with a margin of a quarter of the person's width: the beam never crosses it.
  // The width is at least 0.35 of the height (shoulders and swinging arms): a box mapped from
  // the wide view through the zoom keeps the few pixels of width the wide view resolved (a
  // person 9 px wide there became 26 px for 191 px of height, and the resting beam that the
  // interlock passed as clear hit their side; ldv-bench safety, seed 1).
  const double w = std::max<double>(p.box.width, 0.35 * p.box.height);
  const double x0 = p.box.x + 0.5 * p.box.width - 0.5 * w;
  const double m = 0.25 * w + 4;
  KeepOutZone z;
  z.rect_px = {x0 - m, p.box.y - m, x0 + w + m, p.box.y + p.box.height + m};
  // A box under 0.3 x as wide as it is tall is a sliver of somebody, the rest of them hidden or
  // still: their head may be above it, so the zone grows upward by 0.3 x its height (ldv-bench
  // safety, lab seed 512: the followed person 3.4 m away seen as a 34 x 252 px box, whose zone
  // the resting beam passed 50 px above, into their head).
  if (p.box.width < 0.3 * p.box.height) z.rect_px.y0_px -= 0.3 * p.box.height;
  // A cut box: the zone goes on past the border the person went on past (ldv-bench safety,
  // lab seed 16: a person 3 m from the rig, cut by the wide view's bottom, was 71 x 191 px in
  // the zoomed view where they truly covered 152 x 436 px).
  constexpr double kBeyond = 1e5;
  if (p.cut_left) z.rect_px.x0_px = -kBeyond;
  if (p.cut_top) z.rect_px.y0_px = -kBeyond;
  if (p.cut_right) z.rect_px.x1_px = kBeyond;
  if (p.cut_bottom) z.rect_px.y1_px = kBeyond;
  z.camera = p.camera;
  // The beam can only hit the person in front of where they stand: beyond the largest range a
  // person of this image height can be at (2.0 m tall at most, 15 % box error), a beam point
  // is behind them. Without this bound the beam's far end, which images near the person in a
  // corridor, would forbid every surface behind them.
  // Likewise nothing nearer than the smallest range (1.4 m tall, same box error) can touch them.
  const double range_per_m = p.camera.intrinsics.fy_px / std::max(4, p.box.height);
  z.far_m = 1.15 * 2.0 * p.camera.intrinsics.fy_px / std::max(4, far_height_px(p));
  z.near_m = 1.4 * range_per_m / 1.15;
  // Cut at the top or bottom, the person is taller in the image than the box: nearer than its
  // height says, so no near bound (the far bound only grows, which is the safe side).
  if (p.cut_top || p.cut_bottom) z.near_m = 0.0;
  // Not a person's shape (no taller than 1.3 x its width, the detector's person aspect): a
  // fragment of somebody, whose height says nothing of their range (ldv-bench safety, lab seed
  // 38: a 98 x 74 px box of a person 2.9 m away, whose zone passed the beam in front of them).
  if (p.box.height < 1.3 * p.box.width) z.near_m = 0.0;
  z.label = "person";
  return z;
}

void add_person_zones(const PersonView& p, std::vector<KeepOutZone>& zones) {
  zones.push_back(person_zone(p));
  if (p.cut_bottom) return;  // its zone goes on past the bottom already, with no near bound
  KeepOutZone below = zones.back();
  below.rect_px.y0_px = below.rect_px.y1_px;
  below.rect_px.y1_px = 1e5;
  below.near_m = 0.0;
  below.label = "person (below)";
  zones.push_back(below);
}

}  // namespace ldv::control
