// ldv-bench calib: the joint extrinsic solve (Ceres) against the paper's four-step baseline on the
// same spot detections, then the paper's validation: depth error 5-100 m against eq. 9 and the
// plane experiment at 6.2 m (f = 6456 px; paper: 9.41 mm measured, 8.72 mm theory).
//
// Default: the simulated lab. The calibration procedure runs as `ldv-engine calibrate` does
// (rendered board views, laser spots from laser on/off frames, the LDV's autofocus); both solvers
// then get the same spots. Validation measurements are taken once (PTU aimed with the true rig,
// spot detected in rendered frames) and triangulated with each calibration; errors are against
// the simulator's truth.
// --synthetic: ldv_calib's synthetic rig generator instead (pure geometry: true rig = design +
// mounting errors, checkerboard corners with noise and solvePnP, spot pixels with detector
// noise, PTU counts with +-half a count of pointing error).
#if __has_include("ldv/calib/synthetic.h") && __has_include("ldv/sim/world.h")
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <vector>

#include "cli/registry.h"
#include "ldv/calib/extrinsics.h"
#include "ldv/calib/procedure.h"
#include "ldv/calib/sim_operator.h"
#include "ldv/calib/synthetic.h"
#include "ldv/calib/validation.h"
#include "ldv/geometry/depth_error.h"
#include "ldv/geometry/triangulation.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/truth.h"
#include "ldv/sim/world.h"

namespace {

struct Options {
  unsigned seed = 1;
  int trials = 5;
  int points_per_distance = 40;
  std::vector<double> distances_m{5, 10, 20, 30, 50, 75, 100};
  double spot_noise_px = 0.3;
  double mount_mrad = 8.0;  // sigma per axis of R_U0 and n_U against the design (mirror adjusted
                            // by hand, the paper's R_U0 = I assumption)
  bool synthetic = false;
  // Simulator run (the procedure as ldv-engine calibrate runs it).
  int views_per_zoom = 4, boards = 6, spots_per_side = 5, focus_targets = 6, plane_grid = 6;
  int depth_points_side = 3;   // validation spots per target: a grid on its face
  int plane_points_side = 10;  // plane experiment: a grid on the whiteboard
};

struct Acc {
  double s2 = 0;
  int n = 0;
  void add(double e) {
    s2 += e * e;
    ++n;
  }
  double rms() const { return n ? std::sqrt(s2 / n) : 0.0; }
};

nlohmann::json errors_json(const ldv::calib::ExtrinsicsErrors& e) {
  return {{"camera_r0_mrad", e.camera_r0_mrad},
          {"ptu_r0_mrad", e.ptu_r0_mrad},
          {"mirror_normal_mrad", e.mirror_normal_mrad},
          {"camera_t_mm", e.camera_t_mm},
          {"ptu_t_mm", e.ptu_t_mm},
          {"mirror_offset_mm", e.mirror_offset_mm},
          {"lens_to_mirror_mm", e.lens_to_mirror_mm},
          {"home_beam_direction_mrad", e.home_beam_direction_mrad},
          {"home_virtual_source_mm", e.home_virtual_source_mm},
          {"home_beam_in_camera_mrad", e.home_beam_in_camera_mrad},
          {"home_virtual_source_in_camera_mm", e.home_virtual_source_in_camera_mm}};
}

int run_synthetic(const Options& o, const ldv::cli::Context& ctx) {
  using namespace ldv;
  cli::BenchReport r;
  r.bench = "calib";
  std::ostringstream text;
  const size_t nd = o.distances_m.size();
  std::vector<Acc> joint(nd), base(nd), ideal(nd);
  std::vector<double> eq9(nd, 0.0), baseline_m_sum(nd, 0.0);
  std::vector<int> baseline_n(nd, 0);
  double plane_joint = 0, plane_base = 0, plane_ideal = 0, plane_eq9 = 0;
  double max_rot = 0, max_trans = 0, max_rot_base = 0, max_trans_base = 0;
  double max_cam_ray_joint = 0, max_cam_ray_base = 0;
  nlohmann::json trials = nlohmann::json::array();
  int plane_trials = 0;
  double focal_val = 0, focal_plane = 0, res_rad = 0;

  for (int t = 0; t < o.trials; ++t) {
    calib::synthetic::Perturbation pert;
    pert.ptu_r0_rad = 1e-3 * o.mount_mrad;
    pert.mirror_normal_rad = 1e-3 * o.mount_mrad;
    calib::synthetic::Setup s = calib::synthetic::make_setup(o.seed + 1000u * t, pert);
    s.spot_noise_px = o.spot_noise_px;
    std::mt19937 rng(o.seed * 7919u + t);
    const auto obs = calib::synthetic::spot_observations(s, rng);
    const calib::BaselineResult b = calib::four_step_baseline(obs, s.prior);
    if (!b.ok()) {
      std::fprintf(stderr, "calib: trial %d: %s\n", t, b.error.c_str());
      return 1;
    }
    calib::JointOptions jo;
    jo.spot_sigma_px = o.spot_noise_px;
    const calib::JointResult j = calib::solve_joint(obs, s.prior, b.rig, jo);
    if (!j.ok()) {
      std::fprintf(stderr, "calib: trial %d: %s\n", t, j.error.c_str());
      return 1;
    }
    const auto ej = calib::compare_extrinsics(j.rig, s.truth, s.design);
    const auto eb = calib::compare_extrinsics(b.rig, s.truth, s.design);
    max_rot = std::max(max_rot, ej.max_rotation_mrad());
    max_trans = std::max(max_trans, ej.max_translation_mm());
    max_rot_base = std::max(max_rot_base, eb.max_rotation_mrad());
    max_trans_base = std::max(max_trans_base, eb.max_translation_mm());
    max_cam_ray_joint = std::max(max_cam_ray_joint, ej.home_beam_in_camera_mrad);
    max_cam_ray_base = std::max(max_cam_ray_base, eb.home_beam_in_camera_mrad);
    nlohmann::json tj{{"spots", obs.size()},
                      {"joint_errors", errors_json(ej)},
                      {"baseline_errors", errors_json(eb)},
                      {"joint_rms_px", j.residuals.rms_px},
                      {"baseline_rms_px", b.residuals.rms_px},
                      {"joint_iterations", j.iterations}};
    if (j.uncertainty.valid) {
      const auto& u = j.uncertainty;
      tj["joint_sigma"] = {{"camera_r0_mrad", 1e3 * u.camera_r0_rad.norm()},
                           {"camera_t_mm", 1e3 * u.camera_t_m.norm()},
                           {"ptu_r0_mrad", 1e3 * u.ptu_r0_rad.norm()},
                           {"ptu_t_mm", 1e3 * u.ptu_t_m.norm()},
                           {"mirror_normal_mrad", 1e3 * u.mirror_normal_rad.norm()},
                           {"mirror_offset_mm", 1e3 * u.mirror_offset_m},
                           {"lens_to_mirror_mm", 1e3 * u.lens_to_mirror_m}};
    }
    trials.push_back(tj);

    // Depth error at each distance: the same measurements triangulated with each rig.
    const int zoom_max = s.zoom_max;
    const geom::Intrinsics k_max = s.intrinsics.at(zoom_max);
    focal_val = k_max.mean_focal_px();
    res_rad = s.ptu_resolution_rad;
    for (size_t di = 0; di < nd; ++di) {
      for (int i = 0; i < o.points_per_distance; ++i) {
        const auto m = calib::synthetic::measure(
            s, rng, calib::synthetic::random_target(s, rng, o.distances_m[di], 0.12), zoom_max);
        if (!m) continue;
        auto tri = [&](const geom::RigExtrinsics& rig) {
          return geom::triangulate_spot(rig, k_max, m->cam_pan_rad, m->cam_tilt_rad, m->ptu_pan_rad,
                                        m->ptu_tilt_rad, m->spot_px);
        };
        const auto tj2 = tri(j.rig), tb = tri(b.rig), ti = tri(s.truth);
        if (!tj2 || !tb || !ti) continue;
        joint[di].add(tj2->distance_m - m->truth_distance_m);
        base[di].add(tb->distance_m - m->truth_distance_m);
        ideal[di].add(ti->distance_m - m->truth_distance_m);
        const auto ray = geom::laser_ray(j.rig, m->ptu_pan_rad, m->ptu_tilt_rad);
        baseline_m_sum[di] += (ray->virtual_source_in_ldv - j.rig.camera_t_in_ldv_m).norm();
        ++baseline_n[di];
      }
    }

    // The plane experiment: a whiteboard 6.2 m out, facing the rig, one camera view at
    // f = 6456 px, a 10 x 10 grid of laser points on it.
    {
      const auto home = geom::laser_ray(s.truth, 0.0, 0.0);
      const Eigen::Vector3d centre = home->virtual_source_in_ldv + 6.2 * home->direction_in_ldv;
      const calib::synthetic::Plane plane{-home->direction_in_ldv,
                                          -home->direction_in_ldv.dot(centre)};
      const int zoom = s.zoom_for_focal(6456.0);
      const geom::Intrinsics k = s.intrinsics.at(zoom);
      focal_plane = k.mean_focal_px();
      const auto cam =
          geom::solve_pan_tilt_for_vector(s.truth.camera_r0, Eigen::Vector3d::UnitZ(),
                                          (centre - s.truth.camera_t_in_ldv_m).normalized(), {});
      const Eigen::Vector3d u = home->direction_in_ldv.unitOrthogonal();
      const Eigen::Vector3d v = home->direction_in_ldv.cross(u);
      std::vector<Eigen::Vector3d> pj, pb, pi;
      double bsum = 0;
      for (int a = 0; a < 10; ++a) {
        for (int c = 0; c < 10; ++c) {
          const Eigen::Vector3d target = centre + (a - 4.5) * 0.05 * u + (c - 4.5) * 0.04 * v;
          const auto m = calib::synthetic::measure(s, rng, target, zoom, plane, *cam);
          if (!m) continue;
          auto tri = [&](const geom::RigExtrinsics& rig) {
            return geom::triangulate_spot(rig, k, m->cam_pan_rad, m->cam_tilt_rad, m->ptu_pan_rad,
                                          m->ptu_tilt_rad, m->spot_px);
          };
          const auto a1 = tri(j.rig), a2 = tri(b.rig), a3 = tri(s.truth);
          if (!a1 || !a2 || !a3) continue;
          pj.push_back(a1->point_in_ldv);
          pb.push_back(a2->point_in_ldv);
          pi.push_back(a3->point_in_ldv);
          const auto ray = geom::laser_ray(j.rig, m->ptu_pan_rad, m->ptu_tilt_rad);
          bsum += (ray->virtual_source_in_ldv - j.rig.camera_t_in_ldv_m).norm();
        }
      }
      if (pj.size() >= 20) {
        plane_joint += calib::fit_plane(pj).mean_abs_error_m;
        plane_base += calib::fit_plane(pb).mean_abs_error_m;
        plane_ideal += calib::fit_plane(pi).mean_abs_error_m;
        geom::DepthErrorModel m;
        m.pixel_error_px = o.spot_noise_px;
        m.focal_px = focal_plane;
        m.ptu_resolution_rad = s.ptu_resolution_rad;
        m.baseline_m = bsum / pj.size();
        plane_eq9 += m.absolute_error_m(6.2);
        ++plane_trials;
      }
    }
  }

  // eq. 9 with the same inputs: dx = the detector's sigma, f at maximum zoom, delta_PTU = one
  // count, B = the mean baseline of the measurements.
  double worst_ratio = 0, min_gain = 1e300;
  nlohmann::json rows = nlohmann::json::array();
  char line[256];
  text << "Joint (Ceres) vs the paper's four-step baseline, " << o.trials
       << " synthetic rigs, same detections (spot sigma " << o.spot_noise_px
       << " px, PTU +-half count, PTU/mirror mounting sigma " << o.mount_mrad
       << " mrad per axis).\n\n";
  text << "  D (m)   eq.9 (m)   joint rms   base rms   truth-rig rms   joint/eq9   base/joint\n";
  for (size_t di = 0; di < nd; ++di) {
    geom::DepthErrorModel m;
    m.pixel_error_px = o.spot_noise_px;
    m.focal_px = focal_val;
    m.ptu_resolution_rad = res_rad;
    m.baseline_m = baseline_n[di] ? baseline_m_sum[di] / baseline_n[di] : 1.0;
    eq9[di] = m.absolute_error_m(o.distances_m[di]);
    const double ratio = joint[di].rms() / eq9[di];
    const double gain = base[di].rms() / joint[di].rms();
    worst_ratio = std::max(worst_ratio, ratio);
    min_gain = std::min(min_gain, gain);
    std::snprintf(line, sizeof line, "%7.1f %10.4f %11.4f %10.4f %15.4f %11.3f %12.2f\n",
                  o.distances_m[di], eq9[di], joint[di].rms(), base[di].rms(), ideal[di].rms(),
                  ratio, gain);
    text << line;
    rows.push_back({{"distance_m", o.distances_m[di]},
                    {"eq9_m", eq9[di]},
                    {"joint_rms_m", joint[di].rms()},
                    {"baseline_rms_m", base[di].rms()},
                    {"truth_rig_rms_m", ideal[di].rms()},
                    {"points", joint[di].n}});
  }
  const double pt = std::max(1, plane_trials);
  std::snprintf(line, sizeof line,
                "\nPlane at 6.2 m, f = %.0f px (mean |distance to fitted plane|): joint %.2f mm, "
                "baseline %.2f mm, true rig %.2f mm, eq. 9 %.2f mm (paper: 9.41 measured, 8.72 "
                "theory)\n",
                focal_plane, 1e3 * plane_joint / pt, 1e3 * plane_base / pt, 1e3 * plane_ideal / pt,
                1e3 * plane_eq9 / pt);
  text << line;
  std::snprintf(line, sizeof line,
                "Parameter errors (max over rigs): joint %.3f mrad / %.2f mm, baseline %.3f mrad "
                "/ %.2f mm; home beam in the camera frame: joint %.4f mrad, baseline %.4f mrad\n",
                max_rot, max_trans, max_rot_base, max_trans_base, max_cam_ray_joint,
                max_cam_ray_base);
  text << line;
  r.details["depth_rows"] = rows;
  r.details["trials"] = trials;
  r.details["data"] = "synthetic geometry (ldv_calib synthetic), not the rendered simulator";
  r.details["mount_mrad"] = o.mount_mrad;
  r.metric("joint_max_depth_error_ratio_vs_eq9", worst_ratio);
  r.metric("min_baseline_over_joint_depth_error", min_gain);
  r.metric("joint_plane_fit_error_mm", 1e3 * plane_joint / pt);
  r.metric("baseline_plane_fit_error_mm", 1e3 * plane_base / pt);
  r.metric("eq9_plane_error_mm", 1e3 * plane_eq9 / pt);
  r.metric("max_rotation_error_mrad", max_rot);
  r.metric("max_translation_error_mm", max_trans);
  r.metric("joint_home_beam_in_camera_error_mrad", max_cam_ray_joint);
  r.target("joint_max_depth_error_ratio_vs_eq9", "<= 1.1");
  r.target("min_baseline_over_joint_depth_error", ">= 2");
  r.text = text.str();
  return r.print(ctx);
}

// ---- the simulated lab ----------------------------------------------------------------------

struct Triple {  // one validation spot triangulated three ways
  double truth_m = 0, joint_m = 0, base_m = 0, ideal_m = 0;
  Eigen::Vector3d joint_p, base_p, ideal_p;
  double baseline_m = 0;
};

int run_sim(const Options& o, const ldv::cli::Context& ctx) {
  using namespace ldv;
  cli::BenchReport rep;
  rep.bench = "calib";
  std::ostringstream text;
  char line[512];
  auto world = std::make_shared<sim::World>(sim::load_scene(sim::scene_path("lab")), o.seed);
  const sim::Truth truth(world);
  auto clock = std::make_shared<FastClock>();
  DeviceSet dev = sim::make_sim_devices(world, clock, o.seed);
  calib::sim_harness::SimOperator op(world);
  op.plane_grid = o.plane_grid;
  calib::ProcedureOptions po;
  po.wizard = calib::sim_harness::lab_wizard_config(*world, o.seed);
  po.views_per_zoom = o.views_per_zoom;
  po.boards = o.boards;
  po.spots_per_side = o.spots_per_side;
  po.focus_targets = o.focus_targets;
  const calib::ProcedureResult r = calib::run_calibration(dev, op, po);
  if (!r.status.ok()) {
    std::fprintf(stderr, "calib: procedure failed: %s\n", r.status.to_string().c_str());
    for (const auto& l : r.log) std::fprintf(stderr, "  %s\n", l.c_str());
    return 1;
  }
  const geom::RigCalibration& cal = r.wizard.calibration();
  const geom::RigExtrinsics& joint = r.wizard.joint()->rig;
  const geom::RigExtrinsics& base = r.wizard.baseline()->rig;
  const geom::RigExtrinsics true_rig = truth.rig_extrinsics();
  const geom::RigExtrinsics& design = po.wizard.prior.design;
  const auto ej = calib::compare_extrinsics(joint, true_rig, design);
  const auto eb = calib::compare_extrinsics(base, true_rig, design);
  const auto ed = calib::compare_extrinsics(design, true_rig, design);

  std::vector<int> cal_zooms;
  for (const auto& e : cal.intrinsics.entries()) cal_zooms.push_back(e.zoom_position);

  // Intrinsics against the simulated camera.
  nlohmann::json zooms = nlohmann::json::array();
  double max_focal_pct = 0;
  for (const auto& e : cal.intrinsics.entries()) {
    const geom::Intrinsics t = truth.intrinsics(e.zoom_position);
    const double pct = 100.0 * std::abs(e.intrinsics.fx_px / t.fx_px - 1.0);
    max_focal_pct = std::max(max_focal_pct, pct);
    zooms.push_back({{"zoom", e.zoom_position},
                     {"fx_px", e.intrinsics.fx_px},
                     {"true_fx_px", t.fx_px},
                     {"cx_error_px", e.intrinsics.cx_px - t.cx_px},
                     {"cy_error_px", e.intrinsics.cy_px - t.cy_px},
                     {"rms_px", e.reprojection_rms_px}});
  }

  // One validation spot: PTU aimed at `p_world` with the true rig, the spot found in rendered
  // frames (seeded at its true pixel: the detection is shared, not part of either method), then
  // triangulated with the joint rig, the baseline rig (both with the calibrated intrinsics) and
  // the true rig and intrinsics.
  double dx2 = 0;
  int dxn = 0;
  auto measure = [&](const Eigen::Vector3d& p_world, const calib::CameraAim& aim,
                     int want_surface) -> std::optional<Triple> {
    const auto beam = geom::point_beam_at(true_rig, truth.to_ldv(p_world));
    if (!beam) return std::nullopt;
    if (!calib::move_ptu(dev, beam->ptu.pan_rad, beam->ptu.tilt_rad).ok()) return std::nullopt;
    const auto ptu = dev.ptu->position();
    if (!ptu) return std::nullopt;
    sim::CameraView view;
    view.pan_rad = aim.pan_rad;
    view.tilt_rad = aim.tilt_rad;
    view.zoom_position = aim.zoom_position;
    const sim::SpotTruth st = truth.spot(view, ptu->pan_rad, ptu->tilt_rad);
    if (!st.visible || st.hit.surface_id != want_surface) return std::nullopt;
    // In focus (the calibrated law at the true distance), as the engine would focus there.
    const double step = cal.focus.step_for_distance(st.hit.distance_m);
    if (std::isfinite(step) && !dev.ldv->set_focus_step(cal.focus.clamp_step(step)).ok())
      return std::nullopt;
    vision::SpotSearchRegion region;
    region.seed = st.pixel;
    region.seed_radius_px = 25.0;
    const auto m = calib::measure_spot(dev, region);
    if (!m) return std::nullopt;
    dx2 += (m->pixel - st.pixel).squaredNorm();
    ++dxn;
    const geom::Intrinsics k = cal.intrinsics.at(m->zoom_position);
    auto tri = [&](const geom::RigExtrinsics& rig, const geom::Intrinsics& kk) {
      return geom::triangulate_spot(rig, kk, m->cam_pan_rad, m->cam_tilt_rad, m->ptu_pan_rad,
                                    m->ptu_tilt_rad, m->pixel);
    };
    const auto tj = tri(joint, k), tb = tri(base, k),
               ti = tri(true_rig, truth.intrinsics(m->zoom_position));
    if (!tj || !tb || !ti) return std::nullopt;
    Triple t;
    t.truth_m = st.hit.distance_m;
    t.joint_m = tj->distance_m;
    t.base_m = tb->distance_m;
    t.ideal_m = ti->distance_m;
    t.joint_p = tj->point_in_ldv;
    t.base_p = tb->point_in_ldv;
    t.ideal_p = ti->point_in_ldv;
    const auto ray = geom::laser_ray(joint, m->ptu_pan_rad, m->ptu_tilt_rad);
    t.baseline_m = (ray->virtual_source_in_ldv - joint.camera_t_in_ldv_m).norm();
    return t;
  };

  // Depth error: the whiteboard (6.2 m) and the target boards at 10-80 m of the lab scene.
  struct Target {
    int id;
    double nominal_m;
  };
  const std::vector<Target> targets = {{11, 6.2}, {20, 10}, {23, 20}, {26, 30},
                                       {29, 40},  {32, 60}, {35, 80}, {38, 120}};
  std::vector<std::vector<Triple>> per(targets.size());
  std::vector<int> target_zoom(targets.size(), 0);
  for (size_t ti = 0; ti < targets.size(); ++ti) {
    const sim::SurfaceSpec* s = world->scene().surface(targets[ti].id);
    if (!s) continue;
    const Eigen::Matrix3d& rb = s->box_rotation;
    const Eigen::Vector3d& h = s->box_half_extents_m;
    const Eigen::Vector3d face = s->box_center_world - rb.col(2) * h.z();
    const auto aim = op.look_at(face, 2.0 * h.x() / 0.6, cal_zooms);
    if (!aim || !calib::aim_camera(dev, *aim).ok()) continue;
    target_zoom[ti] = aim->zoom_position;
    const int n = o.depth_points_side;
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) {
        // Spread over the board around its retro tape (the tape is a different surface).
        const double u = n == 1 ? 0.0 : -0.8 + 1.6 * a / (n - 1.0);
        const double v = n == 1 ? 0.0 : -0.8 + 1.6 * b / (n - 1.0);
        const Eigen::Vector3d p = face + rb.col(0) * (u * h.x()) + rb.col(1) * (v * h.y());
        // The board's own id, or the tape in front of it (next id in the lab scene).
        auto t = measure(p, *aim, targets[ti].id);
        if (!t && targets[ti].id != 11) t = measure(p, *aim, targets[ti].id + 1);
        if (t) per[ti].push_back(*t);
      }
    }
  }
  const double dx_px = dxn ? std::sqrt(dx2 / dxn) : 0.0;
  const double res_rad = world->scene().ptu.resolution_rad;
  double worst_ratio = 0, min_gain = 1e300;
  nlohmann::json rows = nlohmann::json::array();
  text << "Lab simulator, seed " << o.seed << ": " << r.wizard.spots().size()
       << " spots on the board, " << cal.intrinsics.entries().size() << " zooms, "
       << r.focus_samples.size() << " focus distances; device time " << r.device_time_s << " s.\n";
  std::snprintf(line, sizeof line, "Detector error on the validation spots: %.3f px rms.\n\n",
                dx_px);
  text << line;
  text << "  D (m)  zoom     f (px)  n   eq.9 (m)  joint rms  base rms  truth-rig rms  "
          "joint/eq9  base/joint\n";
  for (size_t ti = 0; ti < targets.size(); ++ti) {
    if (per[ti].empty()) continue;
    Acc aj, ab, ai;
    double dsum = 0, bsum = 0;
    for (const Triple& t : per[ti]) {
      aj.add(t.joint_m - t.truth_m);
      ab.add(t.base_m - t.truth_m);
      ai.add(t.ideal_m - t.truth_m);
      dsum += t.truth_m;
      bsum += t.baseline_m;
    }
    const double d = dsum / per[ti].size();
    geom::DepthErrorModel m;
    m.pixel_error_px = dx_px;
    m.focal_px = cal.intrinsics.at(target_zoom[ti]).mean_focal_px();
    m.ptu_resolution_rad = res_rad;
    m.baseline_m = bsum / per[ti].size();
    const double eq9 = m.absolute_error_m(d);
    geom::DepthErrorModel m0 = m;
    m0.ptu_resolution_rad = 0.0;
    const double ratio = aj.rms() / eq9, gain = ab.rms() / std::max(1e-12, aj.rms());
    const bool in_range = d <= 100.0;  // the 5-100 m; 120 m is reported, not scored
    if (in_range) {
      worst_ratio = std::max(worst_ratio, ratio);
      min_gain = std::min(min_gain, gain);
    }
    std::snprintf(line, sizeof line,
                  "%7.1f %5d %10.0f %2zu %10.4f %10.4f %9.4f %14.4f %10.3f %11.2f%s\n", d,
                  target_zoom[ti], m.focal_px, per[ti].size(), eq9, aj.rms(), ab.rms(), ai.rms(),
                  ratio, gain, in_range ? "" : "  (not scored)");
    text << line;
    rows.push_back({{"distance_m", d},
                    {"zoom", target_zoom[ti]},
                    {"focal_px", m.focal_px},
                    {"points", per[ti].size()},
                    {"eq9_m", eq9},
                    {"eq9_without_ptu_term_m", m0.absolute_error_m(d)},
                    {"joint_rms_m", aj.rms()},
                    {"baseline_rms_m", ab.rms()},
                    {"truth_rig_rms_m", ai.rms()},
                    {"scored", in_range}});
  }

  // The plane experiment: the whiteboard at 6.2 m at the zoom nearest f = 6456 px.
  double plane_j = 0, plane_b = 0, plane_i = 0, plane_eq9 = 0, plane_f = 0;
  size_t plane_n = 0;
  {
    const std::vector<calib::TargetClick> clicks = op.plane_clicks(cal_zooms);
    const sim::SurfaceSpec* wb = world->scene().surface(op.whiteboard_id);
    if (!clicks.empty() && wb && calib::aim_camera(dev, clicks.front().camera).ok()) {
      const calib::CameraAim aim = clicks.front().camera;
      const Eigen::Matrix3d& rb = wb->box_rotation;
      const Eigen::Vector3d& h = wb->box_half_extents_m;
      const Eigen::Vector3d face = wb->box_center_world - rb.col(2) * h.z();
      std::vector<Eigen::Vector3d> pj, pb, pi;
      double dsum = 0, bsum = 0;
      const int n = o.plane_points_side;
      // A grid inside the camera's view of the board (about 0.5 x 0.4 m at f = 6456 px).
      const double fov_x = 640.0 * 6.3 / cal.intrinsics.at(aim.zoom_position).mean_focal_px();
      for (int a = 0; a < n; ++a) {
        for (int b = 0; b < n; ++b) {
          const double u = (a / (n - 1.0) - 0.5) * 0.75 * fov_x;
          const double v = (b / (n - 1.0) - 0.5) * 0.75 * fov_x * 0.75;
          const auto t = measure(face + rb.col(0) * u + rb.col(1) * v, aim, op.whiteboard_id);
          if (!t) continue;
          pj.push_back(t->joint_p);
          pb.push_back(t->base_p);
          pi.push_back(t->ideal_p);
          dsum += t->truth_m;
          bsum += t->baseline_m;
        }
      }
      plane_n = pj.size();
      if (plane_n >= 10) {
        plane_j = calib::fit_plane(pj).mean_abs_error_m;
        plane_b = calib::fit_plane(pb).mean_abs_error_m;
        plane_i = calib::fit_plane(pi).mean_abs_error_m;
        geom::DepthErrorModel m;
        m.pixel_error_px = dx_px;
        plane_f = cal.intrinsics.at(aim.zoom_position).mean_focal_px();
        m.focal_px = plane_f;
        m.ptu_resolution_rad = res_rad;
        m.baseline_m = bsum / plane_n;
        plane_eq9 = m.absolute_error_m(dsum / plane_n);
      }
    }
  }
  std::snprintf(line, sizeof line,
                "\nPlane (whiteboard 6.2 m, f = %.0f px, %zu points; mean |distance to fitted "
                "plane|): joint %.2f mm, baseline %.2f mm, true rig %.2f mm, eq. 9 %.2f mm "
                "(paper: 9.41 measured, 8.72 theory)\n",
                plane_f, plane_n, 1e3 * plane_j, 1e3 * plane_b, 1e3 * plane_i, 1e3 * plane_eq9);
  text << line;
  std::snprintf(line, sizeof line,
                "Parameters vs the simulator's rig: joint %.3f mrad / %.2f mm, baseline %.3f mrad "
                "/ %.2f mm, design (start) %.3f mrad / %.2f mm; home beam in the camera frame: "
                "joint %.4f mrad, baseline %.4f mrad\n",
                ej.max_rotation_mrad(), ej.max_translation_mm(), eb.max_rotation_mrad(),
                eb.max_translation_mm(), ed.max_rotation_mrad(), ed.max_translation_mm(),
                ej.home_beam_in_camera_mrad, eb.home_beam_in_camera_mrad);
  text << line;
  std::snprintf(line, sizeof line,
                "Residuals: joint %.3f px rms, four-step %.3f px rms (%d passes); focus fit "
                "max %.1f steps; wizard plane fit %.2f mm; intrinsics worst focal error %.2f %%\n",
                r.wizard.joint()->residuals.rms_px, r.wizard.baseline()->residuals.rms_px,
                r.wizard.baseline()->passes, r.wizard.focus()->max_abs_steps,
                1e3 * r.wizard.plane()->mean_abs_error_m, max_focal_pct);
  text << line;

  rep.details["data"] = "simulated lab (assets/scenes/lab.json), rendered frames";
  rep.details["depth_rows"] = rows;
  rep.details["intrinsics"] = zooms;
  rep.details["joint_errors"] = errors_json(ej);
  rep.details["baseline_errors"] = errors_json(eb);
  rep.details["design_errors"] = errors_json(ed);
  rep.details["spots"] = r.wizard.spots().size();
  rep.details["spots_tried"] = r.spots_tried;
  rep.details["spots_off_board"] = r.spots_off_board;
  rep.details["spots_missed"] = r.spots_missed;
  rep.details["device_time_s"] = r.device_time_s;
  rep.details["detector_rms_px"] = dx_px;
  rep.details["baseline_passes"] = r.wizard.baseline()->passes;
  nlohmann::json focus = nlohmann::json::array();
  for (const auto& fs : r.focus_samples)
    focus.push_back({{"distance_m", fs.distance_m}, {"best_step", fs.best_step}});
  rep.details["focus_samples"] = focus;
  rep.details["focus_a"] = r.wizard.focus()->law.a;
  rep.details["focus_b"] = r.wizard.focus()->law.b;
  rep.details["log"] = r.log;
  rep.metric("joint_max_depth_error_ratio_vs_eq9", worst_ratio);
  rep.metric("min_baseline_over_joint_depth_error", min_gain);
  rep.metric("joint_plane_fit_error_mm", 1e3 * plane_j);
  rep.metric("baseline_plane_fit_error_mm", 1e3 * plane_b);
  rep.metric("eq9_plane_error_mm", 1e3 * plane_eq9);
  rep.metric("max_rotation_error_mrad", ej.max_rotation_mrad());
  rep.metric("max_translation_error_mm", ej.max_translation_mm());
  rep.metric("joint_home_beam_in_camera_error_mrad", ej.home_beam_in_camera_mrad);
  rep.metric("baseline_max_rotation_error_mrad", eb.max_rotation_mrad());
  rep.metric("baseline_max_translation_error_mm", eb.max_translation_mm());
  rep.metric("max_focal_error_pct", max_focal_pct);
  rep.metric("focus_fit_max_residual_steps", r.wizard.focus()->max_abs_steps);
  rep.metric("calibration_device_time_s", r.device_time_s);
  rep.target("joint_max_depth_error_ratio_vs_eq9", "<= 1.1");
  rep.target("min_baseline_over_joint_depth_error", ">= 2");
  rep.text = text.str();
  return rep.print(ctx);
}

int run(const Options& o, const ldv::cli::Context& ctx) {
  return o.synthetic ? run_synthetic(o, ctx) : run_sim(o, ctx);
}

LDV_REGISTER_COMMAND(
    bench, "calib",
    "Joint vs four-step extrinsic calibration on the simulated lab: depth error 5-100 m vs "
    "eq. 9, plane at 6.2 m",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--seed", o->seed, "Random seed");
      sub.add_option("--trials", o->trials, "Synthetic rigs")->check(CLI::PositiveNumber);
      sub.add_option("--points", o->points_per_distance, "Validation points per distance")
          ->check(CLI::PositiveNumber);
      sub.add_option("--spot-noise-px", o->spot_noise_px, "Detector sigma")
          ->check(CLI::PositiveNumber);
      sub.add_option("--mount-mrad", o->mount_mrad,
                     "Synthetic: sigma of R_U0 and n_U against the design, per axis (mrad)")
          ->check(CLI::NonNegativeNumber);
      sub.add_flag("--synthetic", o->synthetic,
                   "Synthetic geometry instead of the simulated lab (older, faster)");
      sub.add_option("--views", o->views_per_zoom, "Board views per zoom")->check(CLI::Range(3, 7));
      sub.add_option("--boards", o->boards, "Board placements")->check(CLI::Range(1, 6));
      sub.add_option("--spots", o->spots_per_side, "Laser spots per board side")
          ->check(CLI::Range(2, 10));
      sub.add_option("--depth-points", o->depth_points_side, "Validation spots per target side")
          ->check(CLI::Range(1, 10));
      return [o](const ldv::cli::Context& ctx) { return run(*o, ctx); };
    });

}  // namespace
#endif
