#pragma once
// The whole of a person from a box of part of them (issue #10).
//
// A person standing still is mostly background to a moving-target detector: what it boxes is
// the part that moved, a torso or a sliver of one, and a box mapped from the wide view into a
// zoomed one keeps only what the wide view resolved (ldv-bench safety, lab seeds 10 and 62: a
// 56 x 148 px box of a person truly 109 x 373 px; a keep-out zone made from it let the beam onto
// their head and the side of their shirt). The colour segmentation of the zoomed view holds the
// rest of them: each piece of clothing is one region, and the head (face, hair) sits on top.
#include <opencv2/core.hpp>

#include "ldv/vision/segmentation.h"

namespace ldv::vision {

struct PersonExtentParams {
  // A region is part of the person when it covers this fraction of the box...
  double min_box_cover = 0.25;
  // ... and is no taller than this many times the box (a wall behind it is taller) and no wider
  // than this many times the larger of the box's width and 0.6 x its height (a person is at
  // most about 0.6 as wide as tall; a box may be a sliver of them).
  double max_height_ratio = 1.5;
  double max_width_ratio = 2.0;
  // A head: a region on top of the grown box, within its column, at most this gap (x the grown
  // width: the neck) above it, and no wider than this x the grown width nor taller than it.
  double head_gap_ratio = 0.2;
  double head_max_width_ratio = 0.8;
  // Legs: a region that starts in the lower half of the grown box or the same gap under it, goes
  // on below it, and is no wider than this x the grown width (the floor is wider).
  double legs_max_width_ratio = 1.2;
};

// `box` grown by the regions of `seg` that make up the person it boxes part of, then by the
// head regions on top of them and the legs below. Never smaller than `box` (clipped to the image;
// `box` itself when there is no segmentation).
cv::Rect person_extent(const Segmentation& seg, const cv::Rect& box,
                       const PersonExtentParams& params = {});

}  // namespace ldv::vision
