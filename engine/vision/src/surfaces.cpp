#include "ldv/vision/surfaces.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace ldv::vision {
namespace {

double distance_to_rect(const Eigen::Vector2d& p, const cv::Rect& r) {
  const double dx = std::max({r.x - p.x(), 0.0, p.x() - (r.x + r.width - 1)});
  const double dy = std::max({r.y - p.y(), 0.0, p.y() - (r.y + r.height - 1)});
  return std::hypot(dx, dy);
}

}  // namespace

std::vector<SurfaceCandidate> rank_surfaces(const Segmentation& seg,
                                            const std::vector<cv::Rect>& people,
                                            const SurfaceParams& params) {
  std::vector<SurfaceCandidate> out;
  if (seg.labels.empty()) return out;
  const cv::Rect image_rect(0, 0, seg.labels.cols, seg.labels.rows);
  const int margin = static_cast<int>(std::ceil(params.person_margin_px));
  std::vector<cv::Rect> keep_out;
  double reach_px = 0.0;
  for (const cv::Rect& p : people) {
    keep_out.push_back(
        cv::Rect(p.x - margin, p.y - margin, p.width + 2 * margin, p.height + 2 * margin) &
        image_rect);
    reach_px = std::max(reach_px, params.max_distance_person_heights * p.height);
  }
  // Pixels within reach of a person: distance to the nearest person box <= reach.
  cv::Mat within_reach;
  if (!people.empty()) {
    cv::Mat not_person(seg.labels.size(), CV_8U, cv::Scalar(255));
    for (const cv::Rect& p : people) not_person(p & image_rect).setTo(0);
    cv::Mat d;
    cv::distanceTransform(not_person, d, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    within_reach = d <= reach_px;
  }
  const double log_span = std::log(100.0);
  for (const Region& r : seg.regions) {
    if (r.area_px < params.min_area_px) continue;
    // Regions on the person are never candidates: the laser must not point at people.
    int inside_person = 0;
    for (const cv::Rect& k : keep_out) {
      const cv::Rect ov = k & r.bbox;
      if (ov.empty()) continue;
      inside_person += cv::countNonZero(seg.labels(ov) == r.id);
    }
    if (inside_person > params.max_person_overlap * r.area_px) continue;
    if (!people.empty()) {  // cheap reject before the distance transform
      double nearest = 1e18;
      for (const cv::Rect& p : people) {
        const cv::Rect grown(p.x - static_cast<int>(reach_px), p.y - static_cast<int>(reach_px),
                             p.width + 2 * static_cast<int>(reach_px),
                             p.height + 2 * static_cast<int>(reach_px));
        if (!(grown & r.bbox).empty()) nearest = 0.0;
      }
      if (nearest > 0.0) continue;
    }

    // Aim point: the maximum of the distance transform of the region minus the keep-out zones.
    const cv::Rect box = cv::Rect(r.bbox.x - 1, r.bbox.y - 1, r.bbox.width + 2, r.bbox.height + 2);
    cv::Mat mask = cv::Mat::zeros(box.size(), CV_8U);
    const cv::Rect inner = box & image_rect;
    mask(inner - box.tl()).setTo(255, seg.labels(inner) == r.id);
    for (const cv::Rect& k : keep_out) {
      const cv::Rect ov = (k & box);
      if (!ov.empty()) mask(ov - box.tl()).setTo(0);
    }
    cv::Mat dist;
    cv::distanceTransform(mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    // With people, the aim point must lie within reach of one of them; the clearance is still
    // measured to the region's own outline (and the keep-out zones).
    cv::Mat reach_mask;
    if (!people.empty()) {
      reach_mask = cv::Mat::zeros(box.size(), CV_8U);
      reach_mask(inner - box.tl()).setTo(255, within_reach(inner));
    }
    double clearance = 0.0;
    cv::Point at;
    cv::minMaxLoc(dist, nullptr, &clearance, nullptr, &at, reach_mask);
    if (clearance < 1.0) continue;

    SurfaceCandidate c;
    c.region_id = r.id;
    c.aim_px = Eigen::Vector2d(at.x + box.x, at.y + box.y);
    c.clearance_px = clearance;
    c.size_term = std::clamp(
        std::log(static_cast<double>(r.area_px) / params.min_area_px) / log_span, 0.0, 1.0);
    c.colour_term = std::clamp(r.red_reflectance, 0.0, 1.0);
    c.smoothness_term = std::clamp(r.smoothness, 0.0, 1.0);
    if (people.empty()) {
      c.proximity_term = 1.0;
    } else {
      double d = 1e18;
      for (const cv::Rect& p : people) d = std::min(d, distance_to_rect(c.aim_px, p));
      c.distance_to_person_px = d;
      if (d > reach_px) continue;
      c.proximity_term = reach_px > 0.0 ? 1.0 - d / reach_px : 1.0;
    }
    c.score = params.weight_size * c.size_term + params.weight_colour * c.colour_term +
              params.weight_smoothness * c.smoothness_term +
              params.weight_proximity * c.proximity_term;
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(),
            [](const SurfaceCandidate& a, const SurfaceCandidate& b) { return a.score > b.score; });
  if (static_cast<int>(out.size()) > params.max_candidates)
    out.resize(static_cast<std::size_t>(params.max_candidates));
  return out;
}

}  // namespace ldv::vision
