#pragma once
// Shared by the beam watch and the empty-view comparison.
#include <opencv2/imgproc.hpp>

namespace ldv::control {

// 255 where any channel of a 3-channel difference image exceeds `grey_levels`, else 0: a shirt
// can match the wall in grey but not in colour.
inline cv::Mat changed_in_any_channel(const cv::Mat& diff_bgr, int grey_levels) {
  cv::Mat channels[3], changed;
  cv::split(diff_bgr, channels);
  cv::max(channels[0], channels[1], changed);
  cv::max(changed, channels[2], changed);
  cv::threshold(changed, changed, grey_levels, 255, cv::THRESH_BINARY);
  return changed;
}

}  // namespace ldv::control
