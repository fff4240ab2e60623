#pragma once
// HARNESS ONLY (ldv-engine calibrate, ldv-bench calib, tests): the operator's hand actions played
// on the simulator. It includes ldv_sim, so engine code never includes it (ldv_calib does not
// link ldv_sim; only executables and tests that do can use this header).
//
// What the scripted operator does, as a person in the lab would:
//   * places the checkerboard (the simulator's movable board) in front of the camera at a distance
//     that fills about half the image at each zoom, tilted differently for every view, and within
//     the laser's reach (3-12 m, facing between camera and mirror) for the extrinsics;
//   * turns the camera to the board or target (looking at it, i.e. with the scene's geometry) and
//     picks a zoom among the calibrated ones;
//   * clicks the retro-reflective targets of the lab scene (Table 2 distances) and a grid on the
//     whiteboard at 6.2 m (Figs. 8-9);
//   * measures the fore-lens-to-mirror distance with a tape measure (1 mm sigma).
// It reads the scene for these (a person sees the board and the targets); the procedure it feeds
// only sees device readings and these hand actions. The design rig is the drawing: the scene's
// rig with its mounting errors (the small angles and the LDV's height error) removed.
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "ldv/calib/procedure.h"
#include "ldv/geometry/pointing.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/world.h"

namespace ldv::calib::sim_harness {

// The lab rig as drawn (assets/scenes/lab.json without its mounting errors), in frame L.
inline geom::RigExtrinsics lab_design_rig(const sim::Scene& scene) {
  sim::Scene drawing = scene;  // only its rig block is used, overwritten with the drawing
  auto pose = [](double x, double y, double z, double pan_deg) {
    return geom::Rigid3{sim::rotation_from_pan_tilt_roll(geom::deg_to_rad(pan_deg), 0.0, 0.0),
                        Eigen::Vector3d(x, y, z)};
  };
  drawing.rig.world_from_ldv = pose(-0.4, -1.2, 0.0, 90.0);
  drawing.rig.world_from_ptu_base = pose(0.0, -1.2, 0.0, 0.0);
  drawing.rig.world_from_camera_base = pose(0.95, -1.25, -0.25, 0.0);
  drawing.rig.mirror_normal_in_ptu = Eigen::Vector3d(-1.0, 0.0, 1.0).normalized();
  drawing.rig.mirror_offset_in_ptu_m = 0.03;
  return drawing.rig_extrinsics();
}

// The prior a person would enter: the drawing and a tape-measured lens-to-mirror distance.
inline ExtrinsicsPrior lab_prior(const sim::World& world, std::uint64_t seed) {
  ExtrinsicsPrior p;
  p.design = lab_design_rig(world.scene());
  std::mt19937_64 rng(seed * 7919u + 17u);
  std::normal_distribution<double> tape(0.0, 0.001);
  p.lens_to_mirror_m = lens_to_mirror_at_home_m(world.rig_extrinsics()) + tape(rng);
  p.lens_to_mirror_sigma_m = 0.002;
  return p;
}

// Wizard defaults for the lab: seven zooms from wide to tele, the scene's board.
inline WizardConfig lab_wizard_config(const sim::World& world, std::uint64_t seed) {
  WizardConfig c;
  const sim::Scene& s = world.scene();
  c.board.inner_cols = s.board.cols;
  c.board.inner_rows = s.board.rows;
  c.board.square_m = s.board.square_m;
  c.image_size = cv::Size(s.ptz.width_px, s.ptz.height_px);
  c.zooms = {0, 2048, 4096, 6144, 8192, 10240, 12288, 14336, 16384};
  c.prior = lab_prior(world, seed);
  c.ptu_resolution_rad = s.ptu.resolution_rad;  // the PTU's data sheet
  c.min_views_per_zoom = 3;
  c.min_boards = 3;
  c.min_spots = 30;
  c.min_focus_samples = 4;
  c.min_plane_points = 16;
  return c;
}

class SimOperator final : public CalibrationOperator {
 public:
  explicit SimOperator(std::shared_ptr<sim::World> world) : world_(std::move(world)) {
    const sim::Scene& s = world_->scene();
    span_x_ = s.board.square_m * (s.board.cols - 1);
    span_y_ = s.board.square_m * (s.board.rows - 1);
  }

  // Retro-reflective targets to use (surface ids), nearest first.
  std::vector<int> focus_target_ids = {21, 24, 27, 30, 33, 36, 39, 42};
  int whiteboard_id = 11;
  int plane_grid = 6;              // plane_grid x plane_grid clicks
  double plane_focal_px = 6456.0;  // the paper's plane test zoom

  std::optional<CameraAim> place_board_for_intrinsics(int zoom, int index, int) override {
    const double f = world_->focal_px_at_zoom(zoom);
    const double w = world_->scene().ptz.width_px;
    const double dist = f * span_x_ / (0.5 * w);  // inner corners over half the image width
    // Offsets in the image (fractions of the half field of view) and tilts (rad about the
    // board's x and y), different for every view.
    static const double views[7][4] = {{0.3, 0.2, 0.55, 0.0},    {-0.3, -0.2, -0.55, 0.0},
                                       {-0.25, 0.25, 0.0, 0.55}, {0.25, -0.25, 0.0, -0.55},
                                       {0.0, 0.0, 0.4, 0.4},     {0.2, -0.2, -0.4, 0.4},
                                       {-0.2, 0.2, 0.4, -0.4}};
    const auto& v = views[index % 7];
    const double half_fov_x = 0.5 * w / f, half_fov_y = 0.5 * world_->scene().ptz.height_px / f;
    const geom::Rigid3 cam = world_->world_from_camera(0.0, 0.0);
    const Eigen::Vector3d centre =
        cam * Eigen::Vector3d(v[0] * half_fov_x * dist, v[1] * half_fov_y * dist, dist);
    place(centre, cam.translation, v[2], v[3]);
    return CameraAim{0.0, 0.0, zoom};
  }

  std::optional<CameraAim> place_board_for_extrinsics(int index, int,
                                                      const std::vector<int>& zooms) override {
    // 3-12 m: the far boards (through the lab's open front) give the laser ray's direction a
    // long lever arm; the near ones the mirror's offset.
    static const double spots[6][5] = {
        {0.3, -1.3, 3.0, 0.35, 0.15},    {-0.35, -1.0, 4.5, -0.3, 0.2},
        {0.8, -1.55, 6.0, 0.25, -0.25},  {0.05, -1.2, 8.5, -0.2, -0.15},
        {0.6, -0.95, 10.0, -0.35, -0.2}, {-0.3, -1.5, 12.0, 0.3, 0.25}};
    const auto& b = spots[index % 6];
    const Eigen::Vector3d centre(b[0], b[1], b[2]);
    // Face between the camera and the mirror so that both see it well.
    const geom::Rigid3 cam0 = world_->world_from_camera(0.0, 0.0);
    const auto ray = geom::laser_ray(world_->rig_extrinsics(), 0.0, 0.0);
    const Eigen::Vector3d mirror = world_->world_from_ldv() * ray->mirror_hit_in_ldv;
    place(centre, 0.5 * (cam0.translation + mirror), b[3], b[4]);
    return look_at(centre, span_x_ / 0.7, zooms);
  }

  void remove_board() override { world_->remove_board(); }

  std::optional<TargetClick> focus_target(int index, int count,
                                          const std::vector<int>& zooms) override {
    const int n = static_cast<int>(focus_target_ids.size());
    if (n == 0) return std::nullopt;
    const int pick =
        count <= 1
            ? 0
            : static_cast<int>(std::lround(double(index) * (n - 1) / std::max(1, count - 1)));
    const sim::SurfaceSpec* tape = world_->scene().surface(focus_target_ids[std::min(pick, n - 1)]);
    if (!tape) return std::nullopt;
    const Eigen::Vector3d centre = tape->box_center_world;
    // The tape about 120 px wide: big enough to click, small enough to stay in view.
    const auto aim = look_at(centre, 2.0 * tape->box_half_extents_m.x() / 0.19, zooms);
    if (!aim) return std::nullopt;
    return click(*aim, centre);
  }

  std::vector<TargetClick> plane_clicks(const std::vector<int>& zooms) override {
    std::vector<TargetClick> out;
    const sim::SurfaceSpec* wb = world_->scene().surface(whiteboard_id);
    if (!wb || zooms.empty()) return out;
    int zoom = zooms.front();
    for (int z : zooms) {  // the calibrated zoom nearest the paper's f = 6456 px
      if (std::abs(std::log(world_->focal_px_at_zoom(z) / plane_focal_px)) <
          std::abs(std::log(world_->focal_px_at_zoom(zoom) / plane_focal_px)))
        zoom = z;
    }
    const Eigen::Vector3d centre =
        wb->box_center_world - wb->box_rotation.col(2) * wb->box_half_extents_m.z();
    const auto aim = aim_at(centre, zoom);
    if (!aim) return out;
    const TargetClick c0 = click(*aim, centre);
    const double w = world_->scene().ptz.width_px, h = world_->scene().ptz.height_px;
    for (int i = 0; i < plane_grid; ++i) {
      for (int j = 0; j < plane_grid; ++j) {
        TargetClick c = c0;
        c.pixel = Eigen::Vector2d(w * (0.12 + 0.76 * i / (plane_grid - 1.0)),
                                  h * (0.12 + 0.76 * j / (plane_grid - 1.0)));
        out.push_back(c);
      }
    }
    return out;
  }

  // The camera turned to look at a world point (the optical axis through it).
  std::optional<CameraAim> aim_at(const Eigen::Vector3d& point_world, int zoom) const {
    const geom::Rigid3 base = world_->world_from_camera(0.0, 0.0);
    // world_from_camera(pan, tilt).rotation = base.rotation R_pan R_tilt; its +Z onto the point.
    const auto pt = geom::solve_pan_tilt_for_vector(
        base.rotation, Eigen::Vector3d::UnitZ(), (point_world - base.translation).normalized(), {});
    if (!pt) return std::nullopt;
    return CameraAim{pt->pan_rad, pt->tilt_rad, zoom};
  }

  // Aim at the point with the largest calibrated zoom at which `size_m` spans at most the image
  // width (the operator zooms in until the object fills the view).
  std::optional<CameraAim> look_at(const Eigen::Vector3d& point_world, double size_m,
                                   const std::vector<int>& zooms) const {
    if (zooms.empty()) return std::nullopt;
    const double range = (point_world - world_->world_from_camera(0.0, 0.0).translation).norm();
    int zoom = zooms.front();
    for (int z : zooms)
      if (world_->focal_px_at_zoom(z) * size_m / range <= world_->scene().ptz.width_px)
        zoom = std::max(zoom, z);
    return aim_at(point_world, zoom);
  }

 private:
  // Board centred at `centre`, facing `viewer`, turned by `a` about its x and `b` about its y.
  void place(const Eigen::Vector3d& centre, const Eigen::Vector3d& viewer, double a, double b) {
    const Eigen::Vector3d n = (centre - viewer).normalized();
    const Eigen::Vector3d x = Eigen::Vector3d(0, 1, 0).cross(n).normalized();
    const Eigen::Vector3d y = n.cross(x);
    Eigen::Matrix3d r;
    r << x, y, n;
    r = r * geom::rot_tilt(a) * geom::rot_pan(b);
    world_->set_board_pose({r, centre - r * Eigen::Vector3d(0.5 * span_x_, 0.5 * span_y_, 0.0)});
  }

  TargetClick click(const CameraAim& aim, const Eigen::Vector3d& point_world) const {
    TargetClick c;
    c.camera = aim;
    sim::CameraView v;
    v.pan_rad = aim.pan_rad;
    v.tilt_rad = aim.tilt_rad;
    v.zoom_position = aim.zoom_position;
    const auto px = world_->project(v, point_world);
    c.pixel = px ? *px
                 : Eigen::Vector2d(0.5 * (world_->scene().ptz.width_px - 1),
                                   0.5 * (world_->scene().ptz.height_px - 1));
    const double range = (point_world - world_->world_from_camera(0.0, 0.0).translation).norm();
    c.distance_guess_m = std::max(5.0, 5.0 * std::round(range / 5.0));  // "about 20 m"
    return c;
  }

  std::shared_ptr<sim::World> world_;
  double span_x_ = 0.64, span_y_ = 0.4;
};

}  // namespace ldv::calib::sim_harness
