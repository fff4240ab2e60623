#include "ldv/vision/heads.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace ldv::vision {

namespace {
// A head's size, shape and fill: `area_px` skin pixels in `box`.
bool head_shaped(const cv::Rect& box, int area_px, const HeadParams& params) {
  if (box.width <= 0 || box.height <= 0) return false;
  if (area_px < params.min_area_px || box.width > params.max_side_px ||
      box.height > params.max_side_px)
    return false;
  const double aspect = double(box.height) / box.width;
  const double fill = double(area_px) / (double(box.width) * box.height);
  return aspect >= params.min_aspect && aspect <= params.max_aspect && fill >= params.min_fill &&
         fill <= params.max_fill;
}
}  // namespace

std::vector<cv::Rect> skin_heads(const cv::Mat& frame_bgr, const HeadParams& params) {
  std::vector<cv::Rect> out;
  if (frame_bgr.empty() || frame_bgr.type() != CV_8UC3) return out;
  cv::Mat ycrcb, skin;
  cv::cvtColor(frame_bgr, ycrcb, cv::COLOR_BGR2YCrCb);
  cv::inRange(ycrcb, cv::Scalar(params.y_min, params.cr_min, params.cb_min),
              cv::Scalar(255, params.cr_max, params.cb_max), skin);
  // Sensor noise makes single skin-coloured pixels on any warm surface, and a head seen against
  // a door frame or a pole of wood joins them: opening by a disc a little smaller than a far
  // head (ldv-bench safety, seed 449: a 9 px head against a 3 px pole) parts them.
  cv::morphologyEx(skin, skin, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(skin, labels, stats, centroids, 8, CV_32S);
  for (int i = 1; i < n; ++i) {
    const cv::Rect box(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                       stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    if (head_shaped(box, stats.at<int>(i, cv::CC_STAT_AREA), params)) out.push_back(box);
  }
  return out;
}

std::vector<cv::Rect> skin_heads(const Segmentation& seg, const HeadParams& params) {
  std::vector<cv::Rect> out;
  for (const Region& r : seg.regions) {
    if (std::min(r.bbox.width, r.bbox.height) < params.min_region_side_px) continue;
    if (!head_shaped(r.bbox, r.area_px, params)) continue;
    cv::Mat bgr(1, 1, CV_8UC3, cv::Scalar(r.mean_bgr[0], r.mean_bgr[1], r.mean_bgr[2]));
    cv::Mat ycrcb;
    cv::cvtColor(bgr, ycrcb, cv::COLOR_BGR2YCrCb);
    const cv::Vec3b c = ycrcb.at<cv::Vec3b>(0, 0);
    if (c[0] >= params.y_min && c[1] >= params.cr_min && c[1] <= params.cr_max &&
        c[2] >= params.cb_min && c[2] <= params.cb_max)
      out.push_back(r.bbox);
  }
  return out;
}

}  // namespace ldv::vision
