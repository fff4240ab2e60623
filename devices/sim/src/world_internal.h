#pragma once
// World internals shared with the renderer (private to ldv_sim).
#include <vector>

#include "ldv/sim/world.h"
#include "world_geometry.h"

namespace ldv::sim {

// One piece of a person's walk: standing (from == to) or walking from -> to.
struct WalkSegment {
  double t0 = 0, t1 = 0;
  Eigen::Vector3d from, to;
  Eigen::Vector3d facing;
};

struct PersonTimeline {
  const PersonSpec* spec = nullptr;
  std::vector<WalkSegment> segments;  // one cycle, times relative to the walk's start
  double cycle_s = 0;
};

struct World::Impl {
  detail::Geometry geometry;
  std::vector<PersonTimeline> people;
  // Mirror centre in U (the plane's closest point to U's origin).
  Eigen::Vector3d mirror_center_in_ptu = Eigen::Vector3d::Zero();
};

}  // namespace ldv::sim
