#pragma once
// The simulator's first person of a scene, seen at time 0 in the wide view turned to their
// middle: the frame and their true box, for the vision tests that need a rendered person.
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "ldv/geometry/pointing.h"
#include "ldv/sim/render.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/truth.h"
#include "ldv/sim/world.h"

namespace ldv::vision::testing {

struct SimPerson {
  cv::Mat frame;
  cv::Rect truth;  // the person's true box in `frame`
};

// Empty when the scene has nobody or the camera cannot turn to them.
inline std::optional<SimPerson> sim_person(const std::string& scene) {
  auto world = std::make_shared<sim::World>(sim::load_scene(sim::scene_path(scene)), 1);
  const sim::Truth truth(world);
  const auto people = truth.people(0.0);
  if (people.empty()) return std::nullopt;
  const geom::RigExtrinsics rig = truth.rig_extrinsics();
  const Eigen::Vector3d mid = 0.5 * (people.front().head_world + people.front().feet_world);
  const Eigen::Vector3d dir = (truth.to_ldv(mid) - rig.camera_t_in_ldv_m).normalized();
  const auto pt = geom::solve_pan_tilt_for_vector(rig.camera_r0, Eigen::Vector3d::UnitZ(), dir, {});
  if (!pt) return std::nullopt;
  sim::CameraView view;
  view.pan_rad = pt->pan_rad;
  view.tilt_rad = pt->tilt_rad;
  const auto boxes = truth.person_boxes(view);
  if (boxes.empty()) return std::nullopt;
  return SimPerson{sim::Renderer(world).render(view), boxes.front().box};
}

}  // namespace ldv::vision::testing
