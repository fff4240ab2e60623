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
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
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
  int depth_points_side = 3;    // validation spots per target: a grid on its face
  int plane_points_side = 10;   // plane experiment: a grid on the whiteboard
  std::string save_extrinsics;  // write the extrinsics data with the truth beside it (JSON)
  std::string replay;           // diagnostics on such a file instead of a run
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

// ---- saved extrinsics data and the diagnostics on it (--save-extrinsics / --replay) ---------
// The extrinsics step's data (spots, board corners, the calibrated intrinsics) with the
// simulator's truth beside it (true rig, true board poses, true intrinsics), so the solvers can
// be compared on the same data in seconds: which input error costs the joint solve what.

nlohmann::json vec_json(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}
Eigen::Vector3d vec3(const nlohmann::json& j) {
  return Eigen::Vector3d(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}
nlohmann::json mat_json(const Eigen::Matrix3d& m) {
  nlohmann::json a = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a.push_back(m(r, c));
  return a;
}
Eigen::Matrix3d mat3(const nlohmann::json& j) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = j[3 * r + c];
  return m;
}
nlohmann::json rigid_json(const ldv::geom::Rigid3& p) {
  return {{"r", mat_json(p.rotation)}, {"t", vec_json(p.translation)}};
}
ldv::geom::Rigid3 rigid_from(const nlohmann::json& j) {
  return {mat3(j["r"]), vec3(j["t"])};
}
nlohmann::json rig_json(const ldv::geom::RigExtrinsics& r) {
  return {{"camera_r0", mat_json(r.camera_r0)},
          {"camera_t", vec_json(r.camera_t_in_ldv_m)},
          {"ptu_r0", mat_json(r.ptu_r0)},
          {"ptu_t", vec_json(r.ptu_t_in_ldv_m)},
          {"n_u", vec_json(r.mirror_normal_in_ptu)},
          {"d_u", r.mirror_offset_in_ptu_m}};
}
ldv::geom::RigExtrinsics rig_from(const nlohmann::json& j) {
  ldv::geom::RigExtrinsics r;
  r.camera_r0 = mat3(j["camera_r0"]);
  r.camera_t_in_ldv_m = vec3(j["camera_t"]);
  r.ptu_r0 = mat3(j["ptu_r0"]);
  r.ptu_t_in_ldv_m = vec3(j["ptu_t"]);
  r.mirror_normal_in_ptu = vec3(j["n_u"]);
  r.mirror_offset_in_ptu_m = j["d_u"];
  return r;
}
nlohmann::json intr_json(const ldv::geom::Intrinsics& k) {
  return {{"fx", k.fx_px}, {"fy", k.fy_px}, {"cx", k.cx_px},   {"cy", k.cy_px},
          {"k1", k.k1},    {"k2", k.k2},    {"w", k.width_px}, {"h", k.height_px}};
}
ldv::geom::Intrinsics intr_from(const nlohmann::json& j) {
  ldv::geom::Intrinsics k;
  k.fx_px = j["fx"];
  k.fy_px = j["fy"];
  k.cx_px = j["cx"];
  k.cy_px = j["cy"];
  k.k1 = j["k1"];
  k.k2 = j["k2"];
  k.width_px = j["w"];
  k.height_px = j["h"];
  return k;
}

// What the diagnostics need, loaded or taken from a run.
struct ExtrinsicsData {
  ldv::calib::ExtrinsicsPrior prior;
  ldv::geom::RigExtrinsics truth;
  std::vector<ldv::calib::SpotObservation> spots;
  std::vector<ldv::calib::BoardObservation> boards;
  std::vector<ldv::geom::Rigid3> true_camera_from_board;  // by position in `boards`
  std::vector<ldv::geom::ZoomIntrinsics> calibrated;      // the intrinsics table
  std::vector<std::pair<int, ldv::geom::Intrinsics>> true_intrinsics;
  struct Probe {  // a validation geometry: a point on a lab target and the camera aim used
    Eigen::Vector3d point_in_ldv;
    double cam_pan_rad, cam_tilt_rad;
    int zoom;
    double nominal_m;
  };
  std::vector<Probe> probes;
};

nlohmann::json data_json(const ExtrinsicsData& d) {
  nlohmann::json j;
  j["design"] = rig_json(d.prior.design);
  j["lens_to_mirror_m"] = d.prior.lens_to_mirror_m;
  j["lens_to_mirror_sigma_m"] = d.prior.lens_to_mirror_sigma_m;
  j["truth"] = rig_json(d.truth);
  for (const auto& s : d.spots)
    j["spots"].push_back({{"board", s.board_id},
                          {"cam", {s.cam_pan_rad, s.cam_tilt_rad}},
                          {"zoom", s.zoom_position},
                          {"k", intr_json(s.intrinsics)},
                          {"px", {s.spot_px.x(), s.spot_px.y()}},
                          {"ptu", {s.ptu_pan_rad, s.ptu_tilt_rad}},
                          {"plane_n", vec_json(s.board.normal_in_camera)},
                          {"plane_d", s.board.offset_m}});
  for (size_t i = 0; i < d.boards.size(); ++i) {
    const auto& b = d.boards[i];
    nlohmann::json c = nlohmann::json::array(), o = nlohmann::json::array();
    for (const auto& p : b.corners_px) c.push_back({p.x(), p.y()});
    for (const auto& p : b.corners_in_board_m) o.push_back({p.x(), p.y(), p.z()});
    j["boards"].push_back({{"board", b.board_id},
                           {"cam", {b.cam_pan_rad, b.cam_tilt_rad}},
                           {"zoom", b.zoom_position},
                           {"k", intr_json(b.intrinsics)},
                           {"corners", c},
                           {"object", o},
                           {"pose", rigid_json(b.camera_from_board)},
                           {"rms", b.reprojection_rms_px},
                           {"true_pose", rigid_json(d.true_camera_from_board[i])}});
  }
  for (const auto& e : d.calibrated)
    j["calibrated"].push_back({{"zoom", e.zoom_position},
                               {"k", intr_json(e.intrinsics)},
                               {"rms", e.reprojection_rms_px}});
  for (const auto& [z, k] : d.true_intrinsics)
    j["true_intrinsics"].push_back({{"zoom", z}, {"k", intr_json(k)}});
  for (const auto& p : d.probes)
    j["probes"].push_back({{"p", vec_json(p.point_in_ldv)},
                           {"cam", {p.cam_pan_rad, p.cam_tilt_rad}},
                           {"zoom", p.zoom},
                           {"nominal_m", p.nominal_m}});
  return j;
}

ExtrinsicsData data_from(const nlohmann::json& j) {
  ExtrinsicsData d;
  d.prior.design = rig_from(j["design"]);
  d.prior.lens_to_mirror_m = j["lens_to_mirror_m"];
  d.prior.lens_to_mirror_sigma_m = j["lens_to_mirror_sigma_m"];
  d.truth = rig_from(j["truth"]);
  for (const auto& s : j["spots"]) {
    ldv::calib::SpotObservation o;
    o.board_id = s["board"];
    o.cam_pan_rad = s["cam"][0];
    o.cam_tilt_rad = s["cam"][1];
    o.zoom_position = s["zoom"];
    o.intrinsics = intr_from(s["k"]);
    o.spot_px = Eigen::Vector2d(s["px"][0].get<double>(), s["px"][1].get<double>());
    o.ptu_pan_rad = s["ptu"][0];
    o.ptu_tilt_rad = s["ptu"][1];
    o.board.normal_in_camera = vec3(s["plane_n"]);
    o.board.offset_m = s["plane_d"];
    d.spots.push_back(o);
  }
  for (const auto& b : j["boards"]) {
    ldv::calib::BoardObservation o;
    o.board_id = b["board"];
    o.cam_pan_rad = b["cam"][0];
    o.cam_tilt_rad = b["cam"][1];
    o.zoom_position = b["zoom"];
    o.intrinsics = intr_from(b["k"]);
    for (const auto& c : b["corners"])
      o.corners_px.emplace_back(c[0].get<double>(), c[1].get<double>());
    for (const auto& c : b["object"]) o.corners_in_board_m.push_back(vec3(c));
    o.camera_from_board = rigid_from(b["pose"]);
    o.reprojection_rms_px = b["rms"];
    d.boards.push_back(o);
    d.true_camera_from_board.push_back(rigid_from(b["true_pose"]));
  }
  for (const auto& e : j["calibrated"])
    d.calibrated.push_back({e["zoom"].get<int>(), intr_from(e["k"]), e["rms"].get<double>()});
  for (const auto& e : j["true_intrinsics"])
    d.true_intrinsics.emplace_back(e["zoom"].get<int>(), intr_from(e["k"]));
  for (const auto& p : j["probes"])
    d.probes.push_back({vec3(p["p"]), p["cam"][0].get<double>(), p["cam"][1].get<double>(),
                        p["zoom"].get<int>(), p["nominal_m"].get<double>()});
  return d;
}

ldv::geom::Intrinsics true_k(const ExtrinsicsData& d, int zoom) {
  for (const auto& [z, k] : d.true_intrinsics)
    if (z == zoom) return k;
  return {};
}

// Systematic depth error of a rig (noise-free inputs: the true PTU angles for each probe point
// and its true pixel), triangulated with `k_of(zoom)`; rms per nominal distance.
template <typename KOf>
std::vector<std::pair<double, double>> systematic_depth(const ExtrinsicsData& d,
                                                        const ldv::geom::RigExtrinsics& rig,
                                                        KOf k_of) {
  using namespace ldv;
  std::vector<std::pair<double, double>> out;  // (nominal, rms)
  std::vector<double> noms;
  for (const auto& p : d.probes)
    if (std::find(noms.begin(), noms.end(), p.nominal_m) == noms.end()) noms.push_back(p.nominal_m);
  for (double nom : noms) {
    Acc a;
    for (const auto& p : d.probes) {
      if (p.nominal_m != nom) continue;
      const auto beam = geom::point_beam_at(d.truth, p.point_in_ldv);
      if (!beam) continue;
      const geom::Intrinsics kt = true_k(d, p.zoom);
      const geom::Rigid3 cam_from_ldv =
          geom::ldv_from_camera(d.truth, p.cam_pan_rad, p.cam_tilt_rad).inverse();
      const auto px = geom::project(kt, cam_from_ldv * p.point_in_ldv);
      if (!px) continue;
      const auto ref = geom::triangulate_spot(d.truth, kt, p.cam_pan_rad, p.cam_tilt_rad,
                                              beam->ptu.pan_rad, beam->ptu.tilt_rad, *px);
      const auto est = geom::triangulate_spot(rig, k_of(p.zoom), p.cam_pan_rad, p.cam_tilt_rad,
                                              beam->ptu.pan_rad, beam->ptu.tilt_rad, *px);
      if (!ref || !est) continue;
      a.add(est->distance_m - ref->distance_m);
    }
    out.emplace_back(nom, a.rms());
  }
  return out;
}

int run_replay(const std::string& path, const ldv::cli::Context& ctx) {
  using namespace ldv;
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "calib: cannot read %s\n", path.c_str());
    return 1;
  }
  const ExtrinsicsData d = data_from(nlohmann::json::parse(in));
  const geom::ZoomIntrinsicsTable table(d.calibrated);
  auto k_cal = [&](int z) { return table.at(z); };
  auto k_true = [&](int z) { return true_k(d, z); };
  cli::BenchReport rep;
  rep.bench = "calib";
  std::ostringstream text;
  char line[512];

  // Input quality: board poses (solvePnP vs truth) and spot pixels (detected vs true).
  for (size_t i = 0; i < d.boards.size(); ++i) {
    const auto& b = d.boards[i];
    const geom::Rigid3& t = d.true_camera_from_board[i];
    const calib::BoardPlane pe = calib::board_plane(b.camera_from_board);
    const calib::BoardPlane pt = calib::board_plane(t);
    const Eigen::Vector3d centre(0.32, 0.2, 0);
    const double dz = (b.camera_from_board * centre - t * centre).z();
    std::snprintf(line, sizeof line,
                  "board %d zoom %5d f %6.0f (true %6.0f): depth %.2f m, solvePnP centre depth "
                  "error %+.1f mm, plane offset error %+.1f mm, normal %.2f mrad, rms %.3f px\n",
                  b.board_id, b.zoom_position, b.intrinsics.fx_px, k_true(b.zoom_position).fx_px,
                  (t * centre).z(), 1e3 * dz, 1e3 * (pe.offset_m - pt.offset_m),
                  1e3 * std::acos(std::min(1.0, pe.normal_in_camera.dot(pt.normal_in_camera))),
                  b.reprojection_rms_px);
    text << line;
  }
  // True spot pixels: the true ray cut with the true board, projected with the true intrinsics.
  auto true_planes = [&](std::vector<calib::SpotObservation> obs) {
    for (auto& o : obs)
      for (size_t i = 0; i < d.boards.size(); ++i)
        if (d.boards[i].board_id == o.board_id)
          o.board = calib::board_plane(d.true_camera_from_board[i]);
    return obs;
  };
  auto true_k_obs = [&](std::vector<calib::SpotObservation> obs) {
    for (auto& o : obs) o.intrinsics = k_true(o.zoom_position);
    return obs;
  };
  auto true_k_boards = [&](std::vector<calib::BoardObservation> bs) {
    for (auto& b : bs) b.intrinsics = k_true(b.zoom_position);
    return bs;
  };
  std::vector<calib::SpotObservation> exact_px = d.spots;
  {
    Acc e;
    for (auto& o : exact_px) {
      calib::SpotObservation t = o;
      for (size_t i = 0; i < d.boards.size(); ++i)
        if (d.boards[i].board_id == o.board_id)
          t.board = calib::board_plane(d.true_camera_from_board[i]);
      const auto ray = geom::laser_ray(d.truth, o.ptu_pan_rad, o.ptu_tilt_rad);
      const geom::Rigid3 cfl =
          geom::ldv_from_camera(d.truth, o.cam_pan_rad, o.cam_tilt_rad).inverse();
      const Eigen::Vector3d org = cfl * ray->virtual_source_in_ldv;
      const Eigen::Vector3d dir = cfl.rotation * ray->direction_in_ldv;
      const double tt = (t.board.offset_m - t.board.normal_in_camera.dot(org)) /
                        t.board.normal_in_camera.dot(dir);
      const auto px = geom::project(k_true(o.zoom_position), org + tt * dir);
      e.add((*px - o.spot_px).norm());
      o.spot_px = *px;
    }
    std::snprintf(line, sizeof line,
                  "calibration spots: detected vs true pixel %.3f px rms (2D)\n\n", e.rms());
    text << line;
  }

  struct Variant {
    std::string name;
    geom::RigExtrinsics rig;
    double rms_px;
    int iterations;
  };
  std::vector<Variant> vs;
  auto base = [&](const std::string& name, const std::vector<calib::SpotObservation>& obs,
                  int passes) {
    const auto b = calib::four_step_baseline(obs, d.prior, passes);
    vs.push_back({name, b.rig, b.residuals.rms_px, b.passes});
    return b.rig;
  };
  auto joint = [&](const std::string& name, const std::vector<calib::SpotObservation>& obs,
                   const geom::RigExtrinsics& init, calib::JointOptions jo,
                   const std::vector<calib::BoardObservation>& boards) {
    jo.compute_covariance = false;
    const auto j = calib::solve_joint(obs, d.prior, init, jo, boards);
    if (!j.ok()) std::fprintf(stderr, "%s: %s\n", name.c_str(), j.error.c_str());
    vs.push_back({name, j.rig, j.residuals.rms_px, j.iterations});
    return j;
  };
  const geom::RigExtrinsics b1 = base("baseline, 1 pass (paper)", d.spots, 1);
  const geom::RigExtrinsics binf = base("baseline, converged", d.spots, 2000);
  calib::JointOptions frozen;
  frozen.refine_boards = false;
  calib::JointOptions ba;
  joint("joint, solvePnP planes frozen", d.spots, binf, frozen, {});
  joint("joint, from truth, frozen", d.spots, d.truth, frozen, {});
  joint("joint, true planes", true_planes(d.spots), binf, frozen, {});
  joint("joint, true K (spots) + true planes", true_k_obs(true_planes(d.spots)), binf, frozen, {});
  joint("joint, exact spots + true planes + true K", true_k_obs(true_planes(exact_px)), binf,
        frozen, {});
  joint("joint, mirror fixed, frozen", d.spots, binf,
        [&] {
          auto o = frozen;
          o.fix_mirror = true;
          return o;
        }(),
        {});
  auto ba_nof = ba;
  ba_nof.refine_focal = false;
  joint("joint BA, focal held", d.spots, binf, ba_nof, d.boards);
  const calib::JointResult jba = joint("joint BA + focal (default)", d.spots, binf, ba, d.boards);
  for (const auto& [z, f] : jba.focal_scales) {
    std::snprintf(line, sizeof line, "  zoom %d: focal scale %.5f (truth/calibrated %.5f)\n", z, f,
                  k_true(z).fx_px / table.at(z).fx_px);
    text << line;
  }
  joint("joint BA, true K", true_k_obs(d.spots), binf, ba, true_k_boards(d.boards));
  joint("joint BA, from 1-pass baseline", d.spots, b1, ba, d.boards);
  for (double cs : {0.05, 0.1, 0.2}) {
    auto o = ba;
    o.corner_sigma_px = cs;
    joint("joint BA, corner sigma " + std::to_string(cs).substr(0, 4), d.spots, binf, o, d.boards);
  }
  for (double ss : {0.15, 0.6}) {
    auto o = ba;
    o.spot_sigma_px = ss;
    joint("joint BA, spot sigma " + std::to_string(ss).substr(0, 4), d.spots, binf, o, d.boards);
  }
  vs.push_back({"true rig", d.truth, calib::residual_stats(d.truth, d.spots).rms_px, 0});

  text << "variant                                       rms px  iters  beam-cam mrad  src-cam mm  "
          "systematic depth rms (m) at nominal distances (calibrated K)\n";
  for (const auto& v : vs) {
    const auto e = calib::compare_extrinsics(v.rig, d.truth, d.prior.design);
    std::snprintf(line, sizeof line, "%-44s %7.3f %6d %14.4f %11.2f ", v.name.c_str(), v.rms_px,
                  v.iterations, e.home_beam_in_camera_mrad, e.home_virtual_source_in_camera_mm);
    text << line;
    for (const auto& [nom, rms] : systematic_depth(d, v.rig, k_cal)) {
      std::snprintf(line, sizeof line, " %g:%.4f", nom, rms);
      text << line;
    }
    text << "\n";
  }
  text << "\nwith the true intrinsics at validation:\n";
  for (const auto& v : vs) {
    std::snprintf(line, sizeof line, "%-44s", v.name.c_str());
    text << line;
    for (const auto& [nom, rms] : systematic_depth(d, v.rig, k_true)) {
      std::snprintf(line, sizeof line, " %g:%.4f", nom, rms);
      text << line;
    }
    text << "\n";
  }
  rep.text = text.str();
  return rep.print(ctx);
}

// The scripted operator, recording where it placed the board for the extrinsics (truth, for
// --save-extrinsics only).
class RecordingOperator final : public ldv::calib::CalibrationOperator {
 public:
  RecordingOperator(ldv::calib::sim_harness::SimOperator& op, std::shared_ptr<ldv::sim::World> w)
      : op_(op), world_(std::move(w)) {}
  std::vector<ldv::geom::Rigid3> world_from_board;
  std::optional<ldv::calib::CameraAim> place_board_for_intrinsics(int z, int i, int n) override {
    return op_.place_board_for_intrinsics(z, i, n);
  }
  std::optional<ldv::calib::CameraAim> place_board_for_extrinsics(
      int i, int n, const std::vector<int>& zooms) override {
    auto a = op_.place_board_for_extrinsics(i, n, zooms);
    if (auto p = world_->board_pose()) world_from_board.push_back(*p);
    return a;
  }
  void remove_board() override { op_.remove_board(); }
  std::optional<ldv::calib::TargetClick> focus_target(int i, int n,
                                                      const std::vector<int>& zooms) override {
    return op_.focus_target(i, n, zooms);
  }
  std::vector<ldv::calib::TargetClick> plane_clicks(const std::vector<int>& zooms) override {
    return op_.plane_clicks(zooms);
  }

 private:
  ldv::calib::sim_harness::SimOperator& op_;
  std::shared_ptr<ldv::sim::World> world_;
};

// ---- the simulated lab ----------------------------------------------------------------------

struct Triple {  // one validation spot triangulated three ways
  double truth_m = 0, joint_m = 0, base_m = 0, ideal_m = 0, conv_m = 0;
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
  RecordingOperator rec(op, world);
  const calib::ProcedureResult r = calib::run_calibration(dev, rec, po);
  if (!r.status.ok()) {
    std::fprintf(stderr, "calib: procedure failed: %s\n", r.status.to_string().c_str());
    for (const auto& l : r.log) std::fprintf(stderr, "  %s\n", l.c_str());
    return 1;
  }
  const geom::RigCalibration& cal = r.wizard.calibration();
  const geom::RigExtrinsics& joint = r.wizard.joint()->rig;
  // The baseline the metric uses is the paper's: its four sub-steps run once, in sequence
  // (Section III.B lists them once and never iterates). The wizard's converged variant (sub-steps
  // repeated until they stop moving; the joint solve's initialiser) is reported beside it.
  const calib::BaselineResult paper_baseline =
      calib::four_step_baseline(r.wizard.spots(), po.wizard.prior, 1);
  if (!paper_baseline.ok()) {
    std::fprintf(stderr, "calib: %s\n", paper_baseline.error.c_str());
    return 1;
  }
  const geom::RigExtrinsics& base = paper_baseline.rig;
  const geom::RigExtrinsics& conv = r.wizard.baseline()->rig;
  const geom::RigExtrinsics true_rig = truth.rig_extrinsics();
  const geom::RigExtrinsics& design = po.wizard.prior.design;
  const auto ej = calib::compare_extrinsics(joint, true_rig, design);
  const auto eb = calib::compare_extrinsics(base, true_rig, design);
  const auto ec = calib::compare_extrinsics(conv, true_rig, design);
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
    const auto tj = tri(joint, k), tb = tri(base, k), tc = tri(conv, k),
               ti = tri(true_rig, truth.intrinsics(m->zoom_position));
    if (!tj || !tc || !ti) return std::nullopt;
    Triple t;
    t.truth_m = st.hit.distance_m;
    t.joint_m = tj->distance_m;
    // The paper's one-pass rig can miss far targets (rays that do not meet): counted as missed.
    t.base_m = tb ? tb->distance_m : std::numeric_limits<double>::quiet_NaN();
    t.conv_m = tc->distance_m;
    t.ideal_m = ti->distance_m;
    t.joint_p = tj->point_in_ldv;
    t.base_p = tb ? tb->point_in_ldv : tj->point_in_ldv;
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
  std::vector<ExtrinsicsData::Probe> probes;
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
        probes.push_back({truth.to_ldv(p), aim->pan_rad, aim->tilt_rad, aim->zoom_position,
                          targets[ti].nominal_m});
        // The board's own id, or the tape in front of it (next id in the lab scene).
        auto t = measure(p, *aim, targets[ti].id);
        if (!t && targets[ti].id != 11) t = measure(p, *aim, targets[ti].id + 1);
        if (t) per[ti].push_back(*t);
      }
    }
  }
  const double dx_px = dxn ? std::sqrt(dx2 / dxn) : 0.0;
  const double res_rad = world->scene().ptu.resolution_rad;
  double worst_ratio = 0, min_gain = 1e300, min_gain_conv = 1e300;
  nlohmann::json rows = nlohmann::json::array();
  text << "Lab simulator, seed " << o.seed << ": " << r.wizard.spots().size()
       << " spots on the board, " << cal.intrinsics.entries().size() << " zooms, "
       << r.focus_samples.size() << " focus distances; device time " << r.device_time_s << " s.\n";
  std::snprintf(line, sizeof line, "Detector error on the validation spots: %.3f px rms.\n\n",
                dx_px);
  text << line;
  text << "  D (m)  zoom     f (px)  n   eq.9 (m)  joint rms  base rms  conv rms  truth-rig rms  "
          "joint/eq9  base/joint\n";
  for (size_t ti = 0; ti < targets.size(); ++ti) {
    if (per[ti].empty()) continue;
    Acc aj, ab, ai, ac;
    double dsum = 0, bsum = 0;
    for (const Triple& t : per[ti]) {
      aj.add(t.joint_m - t.truth_m);
      if (std::isfinite(t.base_m)) ab.add(t.base_m - t.truth_m);
      ac.add(t.conv_m - t.truth_m);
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
    // A baseline that missed every point here has no rms: its gain is not scored at this row.
    const double ratio = aj.rms() / eq9, gain = ab.n ? ab.rms() / std::max(1e-12, aj.rms()) : 1e300;
    const double gain_conv = ac.rms() / std::max(1e-12, aj.rms());
    const bool in_range = d <= 100.0;  // the 5-100 m; 120 m is reported, not scored
    if (in_range) {
      worst_ratio = std::max(worst_ratio, ratio);
      min_gain = std::min(min_gain, gain);
      min_gain_conv = std::min(min_gain_conv, gain_conv);
    }
    std::snprintf(line, sizeof line,
                  "%7.1f %5d %10.0f %2zu %10.4f %10.4f %9.4f %9.4f %14.4f %10.3f %11.2f%s\n", d,
                  target_zoom[ti], m.focal_px, per[ti].size(), eq9, aj.rms(), ab.rms(), ac.rms(),
                  ai.rms(), ratio, gain, in_range ? "" : "  (not scored)");
    text << line;
    rows.push_back({{"distance_m", d},
                    {"zoom", target_zoom[ti]},
                    {"focal_px", m.focal_px},
                    {"points", per[ti].size()},
                    {"eq9_m", eq9},
                    {"eq9_without_ptu_term_m", m0.absolute_error_m(d)},
                    {"joint_rms_m", aj.rms()},
                    {"baseline_rms_m", ab.rms()},
                    {"converged_baseline_rms_m", ac.rms()},
                    {"baseline_points", ab.n},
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
  rep.metric("min_converged_baseline_over_joint_depth_error", min_gain_conv);
  rep.metric("converged_baseline_home_beam_in_camera_error_mrad", ec.home_beam_in_camera_mrad);
  rep.metric("baseline_home_beam_in_camera_error_mrad", eb.home_beam_in_camera_mrad);
  rep.details["converged_baseline_errors"] = errors_json(ec);
  rep.metric("baseline_max_rotation_error_mrad", eb.max_rotation_mrad());
  rep.metric("baseline_max_translation_error_mm", eb.max_translation_mm());
  rep.metric("max_focal_error_pct", max_focal_pct);
  rep.metric("focus_fit_max_residual_steps", r.wizard.focus()->max_abs_steps);
  rep.metric("calibration_device_time_s", r.device_time_s);
  rep.target("joint_max_depth_error_ratio_vs_eq9", "<= 1.1");
  rep.target("min_baseline_over_joint_depth_error", ">= 2");
  rep.text = text.str();
  if (!o.save_extrinsics.empty()) {
    ExtrinsicsData d;
    d.prior = po.wizard.prior;
    d.truth = true_rig;
    d.spots = r.wizard.spots();
    d.boards = r.wizard.boards();
    for (const auto& b : d.boards) {
      // The placement nearest to solvePnP's pose (a placement whose board was not found has no
      // BoardObservation).
      const geom::Rigid3 cam = world->world_from_camera(b.cam_pan_rad, b.cam_tilt_rad);
      geom::Rigid3 best = b.camera_from_board;
      double best_d = 1e300;
      for (const auto& wb : rec.world_from_board) {
        const geom::Rigid3 c = cam.inverse() * wb;
        const double dd = (c.translation - b.camera_from_board.translation).norm();
        if (dd < best_d) {
          best_d = dd;
          best = c;
        }
      }
      d.true_camera_from_board.push_back(best);
    }
    d.calibrated = cal.intrinsics.entries();
    for (int z : cal_zooms) d.true_intrinsics.emplace_back(z, truth.intrinsics(z));
    for (int z : target_zoom)
      if (std::none_of(cal_zooms.begin(), cal_zooms.end(), [z](int c) { return c == z; }))
        d.true_intrinsics.emplace_back(z, truth.intrinsics(z));
    d.probes = probes;
    std::ofstream out(o.save_extrinsics);
    out << data_json(d).dump(1) << "\n";
  }
  return rep.print(ctx);
}

int run(const Options& o, const ldv::cli::Context& ctx) {
  if (!o.replay.empty()) return run_replay(o.replay, ctx);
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
      sub.add_option("--save-extrinsics", o->save_extrinsics,
                     "Write the extrinsics data with the simulator's truth beside it (JSON)");
      sub.add_option("--replay", o->replay,
                     "Diagnostics of the extrinsic solvers on a --save-extrinsics file");
      return [o](const ldv::cli::Context& ctx) { return run(*o, ctx); };
    });

}  // namespace
#endif
