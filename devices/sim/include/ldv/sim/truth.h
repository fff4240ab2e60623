#pragma once
// The simulator's ground truth, for tests and benchmarks ONLY (the engine never includes this):
// where the beam really lands and at which pixel, the true distance, which surface each pixel
// shows, where the people are in the image, the rig's true extrinsics and the camera's true
// intrinsics at a zoom. The LDV part of the truth (true level, best step, clean speech) is in
// sim_ldv.h.
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "ldv/geometry/camera_model.h"
#include "ldv/geometry/rig.h"
#include "ldv/geometry/rig_calibration.h"
#include "ldv/sim/render.h"
#include "ldv/sim/world.h"

namespace ldv::sim {

struct SpotTruth {
  BeamHit hit;
  bool in_image = false;  // projects inside the image
  bool visible = false;   // in the image and not occluded from the camera
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  Eigen::Vector3d point_in_ldv = Eigen::Vector3d::Zero();
};

struct PersonBox {
  int person_id = 0;
  cv::Rect box;  // tight box of the person's pixels (empty when not in view)
  int pixels = 0;
};

class Truth {
 public:
  explicit Truth(std::shared_ptr<const World> world);

  const World& world() const { return *world_; }
  geom::RigExtrinsics rig_extrinsics() const { return world_->rig_extrinsics(); }
  geom::Intrinsics intrinsics(int zoom_position) const {
    return world_->intrinsics_at_zoom(zoom_position);
  }
  // The beam for given PTU angles / where the PTU is at time_s.
  BeamHit beam(double ptu_pan_rad, double ptu_tilt_rad, double time_s) const;
  BeamHit beam_now(double time_s) const { return world_->trace_beam_at(time_s); }
  double distance_m(double ptu_pan_rad, double ptu_tilt_rad, double time_s) const;
  // The spot as the given camera view sees it.
  SpotTruth spot(const CameraView& view, double ptu_pan_rad, double ptu_tilt_rad) const;
  SpotTruth spot_now(const CameraView& view) const;  // PTU as the world has it at view.time_s
  std::optional<Eigen::Vector2d> project(const CameraView& view,
                                         const Eigen::Vector3d& point_world) const {
    return world_->project(view, point_world);
  }
  Eigen::Vector3d to_ldv(const Eigen::Vector3d& point_world) const;
  Eigen::Vector3d to_world(const Eigen::Vector3d& point_in_ldv) const;

  // CV_32S id per pixel (see world.h ids); people included.
  cv::Mat surface_id_map(const CameraView& view) const;
  std::vector<PersonBox> person_boxes(const CameraView& view) const;
  std::vector<PersonState> people(double time_s) const { return world_->people_at(time_s); }
  // Board inner corners as pixels (row-major), empty entries when behind the camera.
  std::vector<std::optional<Eigen::Vector2d>> board_corner_pixels(const CameraView& view) const;

 private:
  std::shared_ptr<const World> world_;
};

// A calibration copied from the scene's true rig and camera, for development until a calibration
// file exists (issue #5 allows it; labelled "scene rig (dev only)"). The engine then sees only this
// RigCalibration, never the World.
inline geom::RigCalibration dev_calibration_from_scene(const World& world) {
  geom::RigCalibration c;
  c.extrinsics = world.rig_extrinsics();
  std::vector<geom::ZoomIntrinsics> table;
  for (int zoom = 0; zoom <= 16384; zoom += 1024)
    table.push_back({zoom, world.intrinsics_at_zoom(zoom), 0});
  c.intrinsics = geom::ZoomIntrinsicsTable(table);
  c.ptu_resolution_rad = world.scene().ptu.resolution_rad;
  c.source = "scene rig (dev only)";
  return c;
}

}  // namespace ldv::sim
