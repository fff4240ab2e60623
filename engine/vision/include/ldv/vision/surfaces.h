#pragma once
// Surface candidates for the laser (paper Section V.A): segmented background regions near a
// detected person and not on them, ranked by size, colour (red, white and pink reflect the 633 nm
// beam well), smoothness and proximity. Each comes with the pixel to point the beam at: the
// region's pixel farthest from its own outline (and from the person), so small pointing errors
// still land on the surface. The "hypothesis and test" step (point, focus, read the level) then
// picks among these; that lives in ldv_control.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "ldv/vision/segmentation.h"

namespace ldv::vision {

struct SurfaceCandidate {
  int region_id = 0;
  Eigen::Vector2d aim_px{0.0, 0.0};
  double score = 0.0;                  // weighted sum of the terms below, 0..1
  double size_term = 0.0;              // 0..1, log of area between min_area_px and 100x that
  double colour_term = 0.0;            // red reflectance, 0..1
  double smoothness_term = 0.0;        // Region::smoothness
  double proximity_term = 0.0;         // 1 at the person, 0 at max distance (1 without people)
  double distance_to_person_px = 0.0;  // from aim_px to the nearest person box
  double clearance_px = 0.0;           // distance from aim_px to the region's outline
};

struct SurfaceParams {
  int min_area_px = 300;
  double max_distance_person_heights = 2.0;  // search radius around each person
  double person_margin_px = 6.0;             // keep-out margin around a person box
  double max_person_overlap = 0.3;           // a region this much inside a person is "on" them
  double weight_size = 0.3;
  double weight_colour = 0.3;
  double weight_smoothness = 0.2;
  double weight_proximity = 0.2;
  int max_candidates = 8;
};

// Candidates sorted best first. With no people, every region qualifies (proximity term 1).
std::vector<SurfaceCandidate> rank_surfaces(const Segmentation& seg,
                                            const std::vector<cv::Rect>& people,
                                            const SurfaceParams& params = {});

}  // namespace ldv::vision
