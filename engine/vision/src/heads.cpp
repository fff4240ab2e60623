#include "ldv/vision/heads.h"

#include <opencv2/imgproc.hpp>

namespace ldv::vision {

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
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < params.min_area_px || w > params.max_side_px || h > params.max_side_px) continue;
    const double aspect = double(h) / w, fill = double(area) / (double(w) * h);
    if (aspect < params.min_aspect || aspect > params.max_aspect) continue;
    if (fill < params.min_fill || fill > params.max_fill) continue;
    out.emplace_back(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP), w, h);
  }
  return out;
}

}  // namespace ldv::vision
