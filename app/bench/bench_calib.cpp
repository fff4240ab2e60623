// ldv-bench calib: the joint extrinsic solve (Ceres) against the paper's four-step baseline on the
// same spot detections, then the paper's validation: depth error 5-100 m against eq. 9 and the
// plane experiment at 6.2 m (f = 6456 px; paper: 9.41 mm measured, 8.72 mm theory).
//
// Data: ldv_calib's synthetic rig generator (pure geometry: true rig = design + mounting errors,
// checkerboard corners with noise and solvePnP, spot pixels with detector noise, PTU counts with
// +-half a count of pointing error). The simulator-rendered flow is `ldv-engine calibrate`.
#if __has_include("ldv/calib/synthetic.h")
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <vector>

#include "cli/registry.h"
#include "ldv/calib/extrinsics.h"
#include "ldv/calib/synthetic.h"
#include "ldv/calib/validation.h"
#include "ldv/geometry/depth_error.h"
#include "ldv/geometry/triangulation.h"

namespace {

struct Options {
  unsigned seed = 1;
  int trials = 5;
  int points_per_distance = 40;
  std::vector<double> distances_m{5, 10, 20, 30, 50, 75, 100};
  double spot_noise_px = 0.3;
  double mount_mrad = 8.0;  // sigma per axis of R_U0 and n_U against the design (mirror adjusted
                            // by hand, the paper's R_U0 = I assumption)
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

int run(const Options& o, const ldv::cli::Context& ctx) {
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

LDV_REGISTER_COMMAND(
    bench, "calib",
    "Joint vs four-step extrinsic calibration: depth error 5-100 m vs eq. 9, "
    "plane at 6.2 m",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--seed", o->seed, "Random seed");
      sub.add_option("--trials", o->trials, "Synthetic rigs")->check(CLI::PositiveNumber);
      sub.add_option("--points", o->points_per_distance, "Validation points per distance")
          ->check(CLI::PositiveNumber);
      sub.add_option("--spot-noise-px", o->spot_noise_px, "Detector sigma")
          ->check(CLI::PositiveNumber);
      sub.add_option("--mount-mrad", o->mount_mrad,
                     "Sigma of R_U0 and n_U against the design, per axis (mrad)")
          ->check(CLI::NonNegativeNumber);
      return [o](const ldv::cli::Context& ctx) { return run(*o, ctx); };
    });

}  // namespace
#endif
