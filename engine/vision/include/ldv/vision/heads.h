#pragma once
// Heads in one still frame by the colour of skin (issue #10: people who stood still since
// before the camera's first frame).
//
// Every other person cue of the engine is a change: the target detector's background model and
// the beam watch's reference both learn somebody who never moves, and an empty view of the scene
// learnt while they stood still holds them too. The one cue left in a single frame is how a
// person looks. Skin has a narrow chrominance whatever its brightness, so a face or a bare head
// shows as a compact blob in the Cr-Cb plane (the box of Chai and Ngan, IEEE TCSVT 1999, used
// as published). Skin-toned surfaces (wood, terracotta) pass the colour test too; a head is
// compact (an ellipse fills about 0.79 of its box), while a door or a panel is a rectangle that
// fills its box, so blobs that fill it almost wholly are walls. What slips through is kept out
// needlessly: the safe side. Not found: a head seen from behind (hair only), a face against
// skin-toned wood (one blob with it: the test on segmentation regions below parts them when the
// head is large), and anyone whose skin lies outside the box.
#include <opencv2/core.hpp>
#include <vector>

#include "ldv/vision/segmentation.h"

namespace ldv::vision {

struct HeadParams {
  int cr_min = 133, cr_max = 173;  // Chai and Ngan's skin box in 8-bit YCrCb
  int cb_min = 77, cb_max = 127;
  int y_min = 40;         // darker pixels' chrominance is mostly noise
  int min_area_px = 12;   // a head 25 m away is ~7 px across in the widest view
  int max_side_px = 200;  // a head 1.5 m from a camera zoomed to 1600 px is ~200 px
  // Height / width: a face is taller than wide, and a head seen from the side, its back hair,
  // narrower still (ldv-bench safety, seed 449: 9 x 20 px).
  double min_aspect = 0.6, max_aspect = 2.5;
  double min_fill = 0.4, max_fill = 0.9;  // skin pixels / box area
  // By regions only: no head with a side under this. A face joins a wall behind it when the
  // head is near and large (crossers 4 m from the rig: 40 px and more even in the widest view);
  // the small far heads are the pixel test's. A thin skin-toned piece of the corridor's woodwork
  // (8 x 18 px) taken for one kept the beam off the candidates beside the followed person for
  // three selections (ldv-bench mission, seed 101).
  int min_region_side_px = 12;
};

// Boxes of head-like skin blobs in `frame_bgr` (CV_8UC3), in its pixels.
std::vector<cv::Rect> skin_heads(const cv::Mat& frame_bgr, const HeadParams& params = {});

// The same test on the regions of a colour segmentation of the frame: a region of skin colour
// (its mean) with a head's size, shape and fill. It finds the face that the pixel test joins to
// a skin-toned wall behind it (brick, terracotta: ldv-bench safety, lab seed 62, a crosser's
// head and the wall behind as one 182 x 145 px blob), since the segmentation parts regions by
// their colour difference, not only by the skin box. Heads under the segmentation's smallest
// region (64 px) are the pixel test's.
std::vector<cv::Rect> skin_heads(const Segmentation& seg, const HeadParams& params = {});

}  // namespace ldv::vision
