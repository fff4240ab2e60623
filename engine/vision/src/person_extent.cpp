#include "ldv/vision/person_extent.h"

#include <algorithm>
#include <vector>

namespace ldv::vision {

cv::Rect person_extent(const Segmentation& seg, const cv::Rect& box,
                       const PersonExtentParams& params) {
  if (seg.labels.empty() || seg.regions.empty()) return box;
  const cv::Rect image(0, 0, seg.labels.cols, seg.labels.rows);
  const cv::Rect in = box & image;
  if (in.empty()) return in;
  std::vector<int> inside(seg.regions.size(), 0);
  for (int v = in.y; v < in.br().y; ++v) {
    const int* row = seg.labels.ptr<int>(v);
    for (int u = in.x; u < in.br().x; ++u)
      if (row[u] >= 0 && row[u] < static_cast<int>(inside.size())) ++inside[row[u]];
  }
  const double max_w = params.max_width_ratio * std::max<double>(in.width, 0.6 * in.height);
  const double max_h = params.max_height_ratio * in.height;
  std::vector<bool> joined(seg.regions.size(), false);
  cv::Rect grown = in;
  for (const Region& r : seg.regions) {
    if (inside[r.id] < params.min_box_cover * in.area()) continue;
    if (r.bbox.width > max_w || r.bbox.height > max_h) continue;
    joined[r.id] = true;
    grown |= r.bbox;
  }
  // The head on top and the legs below, within the grown box's column: a face and its hair
  // are two regions, so two passes (one may rest on the other rather than on the shoulders).
  for (int pass = 0; pass < 2; ++pass) {
    const double gap = params.head_gap_ratio * grown.width;
    const double x0 = grown.x - gap, x1 = grown.br().x + gap;
    cv::Rect stacked = grown;
    for (const Region& r : seg.regions) {
      if (joined[r.id]) continue;
      const cv::Rect& b = r.bbox;
      if (b.x < x0 || b.br().x > x1) continue;
      const bool head = b.y < grown.y && b.br().y >= grown.y - gap &&
                        b.width <= params.head_max_width_ratio * grown.width &&
                        b.height <= grown.width;
      const bool legs = b.br().y > grown.br().y && b.y <= grown.br().y + gap &&
                        b.y >= grown.y + grown.height / 2 &&
                        b.width <= params.legs_max_width_ratio * grown.width;
      if (!head && !legs) continue;
      joined[r.id] = true;
      stacked |= b;
    }
    grown = stacked;
  }
  return grown & image;
}

}  // namespace ldv::vision
