#pragma once
// The simulated world: the scene's geometry for ray casting, people walking their paths, the
// checkerboard a script can move, and the state the simulated devices set (PTU motion, laser,
// focus step, camera pose) so that the renderer and the LDV model agree on where the beam is.
// Thread-safe: const calls may run concurrently with the setters (a mutex guards the state).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "ldv/geometry/camera_model.h"
#include "ldv/geometry/pointing.h"
#include "ldv/geometry/rig.h"
#include "ldv/sim/scene.h"

namespace ldv::sim {

// Ids in hit records and surface-id maps.
constexpr int kNoSurface = -1;          // sky / nothing
constexpr int kBoardId = 999999;        // the checkerboard
constexpr int kPersonIdBase = 1000000;  // person p shows as kPersonIdBase + p.id

struct BeamHit {
  bool hit = false;     // false: beam goes to the sky / misses the mirror
  int surface_id = -1;  // -1 when it hits a person (kBoardId for the board)
  int person_id = -1;   // >= 0 when the beam is on a person (safety!)
  Eigen::Vector3d point_world = Eigen::Vector3d::Zero();  // where the beam lands
  double distance_m = 0;     // optical path fore lens -> mirror -> point (the focus distance D)
  double incidence_cos = 1;  // |cos| between beam and surface normal
  const SurfaceSpec* surface = nullptr;  // nullptr for people and the board
  SurfaceOptics optics;                  // of whatever was hit (surface, board or clothes)
  Eigen::Vector3d normal_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_world = Eigen::Vector3d::UnitZ();  // outgoing beam
  Eigen::Vector3d mirror_point_world = Eigen::Vector3d::Zero();
  bool missed_mirror = false;  // the beam met the mirror plane outside the mirror
};

// A generic ray-cast result (camera rays, occlusion tests).
struct RayHit {
  double t = 0;         // along the (unit) ray
  int id = kNoSurface;  // surface id, kBoardId or kPersonIdBase + person id
  Eigen::Vector3d point_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_world = Eigen::Vector3d::Zero();  // facing the ray's origin
  Eigen::Vector2d uv_m = Eigen::Vector2d::Zero();          // surface coordinates (textures)
  int part = 0;  // for people: 0 trousers, 1 shirt, 2 head; for boxes: face index
};

struct PersonState {
  int id = 0;
  Eigen::Vector3d head_world = Eigen::Vector3d::Zero();  // head centre
  Eigen::Vector3d mouth_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d feet_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d facing_world = Eigen::Vector3d::UnitZ();  // horizontal unit
  bool talking = false;
  bool visible = true;  // on the scene (not yet / no longer walking is still visible)
  bool walking = false;
};

// One PTU slew: each axis follows its own trapezoidal (or triangular) speed profile from `from`
// to `to`, starting at start_time_s, then settles for settle_s. The world samples it so that the
// beam is known during slews (a safety benchmark checks it).
struct PtuMotion {
  double start_time_s = 0;
  geom::PanTilt from;
  geom::PanTilt to;
  double pan_speed_rad_s = 1.0;
  double tilt_speed_rad_s = 1.0;
  double accel_rad_s2 = 3.0;
  double settle_s = 0.0;

  geom::PanTilt at(double time_s) const;  // true (unquantised) angles
  double arrival_time_s() const;          // both axes reached `to` (before settling)
  double settled_time_s() const { return arrival_time_s() + settle_s; }
  bool moving_at(double time_s) const { return time_s < arrival_time_s(); }
};

// Where the devices are, as the simulated devices set it.
struct BeamState {
  geom::PanTilt ptu;  // true PTU angles at the sampled time
  bool ptu_moving = false;
  bool laser_on = true;
  int focus_step = 0;
};

// The PTZ camera's view for rendering and truth.
struct CameraView {
  double pan_rad = 0;
  double tilt_rad = 0;
  int zoom_position = 0;
  double time_s = 0;
};

class World {
 public:
  World(Scene scene, std::uint64_t seed);
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const Scene& scene() const { return scene_; }
  std::uint64_t seed() const { return seed_; }
  const geom::RigExtrinsics& rig_extrinsics() const { return rig_; }
  const geom::Rigid3& world_from_ldv() const { return scene_.rig.world_from_ldv; }

  // --- geometry -----------------------------------------------------------------------------
  // First hit along origin + t dir (dir unit), t in (t_min, t_max]; people at time_s if
  // include_people, the board if placed.
  std::optional<RayHit> cast_ray(const Eigen::Vector3d& origin_world,
                                 const Eigen::Vector3d& dir_world, double time_s,
                                 bool include_people = true, double t_min = 1e-6,
                                 double t_max = 1e9) const;
  // The LDV beam for the given PTU angles, reflected by the mirror and traced with occlusion by
  // people (the board too, when placed).
  BeamHit trace_beam(double ptu_pan_rad, double ptu_tilt_rad, double time_s) const;
  // The beam where the PTU actually is at time_s (its motion sampled).
  BeamHit trace_beam_at(double time_s) const;
  std::vector<PersonState> people_at(double time_s) const;
  // True if nothing lies between the two points (people included) - e.g. camera to spot.
  bool line_of_sight(const Eigen::Vector3d& a_world, const Eigen::Vector3d& b_world, double time_s,
                     double tolerance_m = 1e-3) const;

  // --- camera model (truth) ---------------------------------------------------------------------
  geom::Intrinsics intrinsics_at_zoom(int zoom_position) const;
  double focal_px_at_zoom(int zoom_position) const;
  geom::Rigid3 world_from_camera(double cam_pan_rad, double cam_tilt_rad) const;
  // Pixel of a world point in the given view, with distortion; empty if behind the camera.
  std::optional<Eigen::Vector2d> project(const CameraView& view,
                                         const Eigen::Vector3d& point_world) const;

  // --- state set by the simulated devices --------------------------------------------------
  // Contract form: a stationary PTU at these angles plus laser flag and focus step.
  void set_beam_state(double ptu_pan_rad, double ptu_tilt_rad, bool laser_on, int focus_step,
                      double time_s);
  void set_ptu_motion(const PtuMotion& motion);
  PtuMotion ptu_motion() const;
  void set_laser(bool on);
  void set_focus_step(int step);
  BeamState beam_state_at(double time_s) const;
  // The camera's current view (the simulated PTZ sets it; time_s is ignored).
  void set_camera_view(const CameraView& view);
  CameraView camera_view() const;

  // --- calibration target ------------------------------------------------------------------
  void set_board_pose(const geom::Rigid3& world_from_board);
  void remove_board();
  std::optional<geom::Rigid3> board_pose() const;
  // Inner corners in W, row-major (j * cols + i), empty when no board is placed.
  std::vector<Eigen::Vector3d> board_corners_world() const;

  // Bumps whenever something static changed (board moved): renderers drop caches.
  std::uint64_t static_version() const;

  // Acceleration data for ldv_sim's own renderer (defined in src/, opaque elsewhere).
  struct Impl;
  const Impl& internals() const { return *impl_; }

 private:
  Scene scene_;
  std::uint64_t seed_;
  geom::RigExtrinsics rig_;
  std::shared_ptr<const Impl> impl_;  // immutable acceleration data

  mutable std::mutex mutex_;
  PtuMotion ptu_motion_;
  bool laser_on_ = true;
  int focus_step_ = 0;
  CameraView camera_view_;
  std::optional<geom::Rigid3> board_pose_;
  std::uint64_t static_version_ = 0;
};

}  // namespace ldv::sim
