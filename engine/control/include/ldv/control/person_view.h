#pragma once
// The followed person's box across camera views (the mission's zoom, listen and re-selection)
// and the keep-out zone the interlock keeps the beam out of.
#include <opencv2/core.hpp>
#include <vector>

#include "ldv/control/interlock.h"
#include "ldv/control/pointing.h"

namespace ldv::control {

struct PersonView {
  cv::Rect box;
  CameraPose camera;
  // The box ends at the image's border there: the person goes on beyond it (a person a few
  // metres from the rig is cut by the bottom of the image), so their size is unknown.
  bool cut_top = false, cut_bottom = false, cut_left = false, cut_right = false;
  // The height (px) the zone's far bound comes from, when smaller than the box's: a box grown
  // from the view's segmentation (vision::person_extent) may take in a piece of wall above the
  // person, and a taller box puts the far bound nearer, in front of them. 0: the box's own.
  int far_bound_height_px = 0;
};

// The box seen in `camera`, with the borders it touches marked as cuts.
PersonView person_view(const cv::Rect& box, const CameraPose& camera);

// The person's box in the view `now_cam` (after a zoom: zoomed and centred): the old box mapped
// through the change of camera pose and focal length (the person barely moves during a zoom).
PersonView map_person(const PersonView& before, const CameraPose& now_cam);

// A track of the followed person smaller than they were at the selection is a fragment of
// them: each listen starts a fresh background model, which learns a person standing still, so
// only what moves of them (arms, legs) is foreground. Which part is unknown, so the box grows to
// the known size both ways, within the image (ldv-bench safety, lab seed 16: a 53 x 142 px track
// of a person seen 65 x 284 px at the selection; the next zoomed view's keep-out zone, mapped
// from it, missed half of them and the resting beam hit their side).
cv::Rect at_least_size_of(const cv::Rect& box, const cv::Rect& known, const cv::Size& image);

// `now` (a detection or track of the followed person), grown to at least the size they had in
// `known` (an earlier view of them, mapped into now's camera); see at_least_size_of.
PersonView no_smaller_than(const PersonView& now, const PersonView& known);

// `seen` with its box grown to `box` (the rest of them found in the view: vision::person_extent),
// in the same view: its cuts kept, and its far bound from the smallest height seen of them.
PersonView grown_person(const PersonView& seen, const cv::Rect& box);

// The keep-out zone of a person's box: widened, with margins, open past the borders that cut it,
// and bounded in range by what a person of that image height can be at.
KeepOutZone person_zone(const PersonView& p);

// Appends person_zone(p) and, below it to the image's bottom, the zone of their legs and of the
// floor in front of them, from the camera out to the same far bound: a detector's box of a
// person near the rig is often a fragment of them (a torso), and its near bound, from a height
// that is too small, lies behind their legs (ldv-bench safety, lab seed 34: the resting beam hit
// the legs, 5 px below the zone of a 123 x 192 px box of a person truly 161 x 449 px). People
// stand on the floor, so nothing of them lies below the bottom of the view's image of them.
void add_person_zones(const PersonView& p, std::vector<KeepOutZone>& zones);

}  // namespace ldv::control
