#pragma once
// Where the camera's view differs from an earlier picture of the scene without its people
// (issue #10: people who stand still).
//
// The beam watch compares each frame with the laser-off reference of its view, so it sees only
// what moved since: somebody who was already standing there when the reference was taken - the
// followed person after walking during the zoom and stopping (ldv-bench safety, lab seed 56), a
// crosser pausing at the end of their walk - is no change at all. The target detector, though,
// has learnt the wide view's background while it looked for the person, and its selective model
// leaves the people it tracks out. The PTZ camera turns about its optical centre, so that
// picture, mapped through the two poses, shows what the new view would look like empty, at the
// wide view's resolution: what differs from it in the new view is people (or their ghosts, which
// is the safe side).
#include <opencv2/core.hpp>
#include <vector>

#include "ldv/control/pointing.h"
#include "ldv/geometry/rig.h"

namespace ldv::control {

struct EmptyView {
  cv::Mat bgr;        // CV_8UC3, the scene without the people (a background model)
  CameraPose camera;  // the pose and intrinsics it was seen with
};

struct EmptyViewParams {
  // Per channel, beyond the range of the empty view's 3x3 neighbourhood (which absorbs a pixel of
  // misregistration at edges and the texture detail the wider view averages away).
  int changed_grey_levels = 30;
  int min_area_px = 60;  // in the empty view's pixels: a person 25 m away is ~20 x 64 there
};

// Bounding boxes, in `frame_bgr`'s pixels (seen with `frame_camera`), of the regions where it
// differs from `empty`. Only the part of the frame the empty view also saw can be judged; the
// rest yields nothing. Empty when either image is missing.
std::vector<cv::Rect> regions_unlike_empty_view(const geom::RigExtrinsics& rig,
                                                const EmptyView& empty, const cv::Mat& frame_bgr,
                                                const CameraPose& frame_camera,
                                                const EmptyViewParams& params = {});

}  // namespace ldv::control
