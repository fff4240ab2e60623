// The paper's extrinsic calibration (Section III.B): R_U0 and the mirror normal taken as designed
// (the paper's R_U0 = I after adjusting the mirror), the lens-to-mirror distance pre-measured, then
// eq. 8 solved in four linear sub-steps (step 2: T_Cx T_Cz T_Ux; step 3: T_Cy T_Uy; step 4: R_C0).
// For each spot i with P_i = R_C0 Rcam_i P_Ci + T_C:
//   P_i = 2 d_i n_i + D_i r_i,   d_i = c_i + g_i . T_U
// (n_i, r_i known from the design mirror; d_U eliminated with the lens-to-mirror distance). D_i is
// eliminated by projecting each equation onto the plane normal to r_i, leaving two linear rows per
// spot in the chosen unknowns.
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>

#include "ldv/calib/extrinsics.h"

namespace ldv::calib {
namespace {

struct SpotRows {
  Eigen::Matrix3d proj;  // I - r r^T
  Eigen::Vector3d n;     // oriented mirror normal (faces the LDV)
  Eigen::Vector3d g;     // d_i = c + g . T_U
  double c = 0.0;
  Eigen::Vector3d q;  // Rcam_i P_Ci (rotated by R_C0 later)
};

// Mirror normal from the design's R_U0 and n_U, oriented as geom::mirror_plane_in_ldv does.
Eigen::Vector3d design_normal(const geom::RigExtrinsics& d, double pan, double tilt, double* sign) {
  const Eigen::Vector3d raw =
      geom::pan_tilt_rotation<double>(d.ptu_r0, pan, tilt) * d.mirror_normal_in_ptu.normalized();
  *sign = raw.z() > 0.0 ? -1.0 : 1.0;
  return *sign * raw;
}

// Residual rows for the 6 translation unknowns (T_C, T_U) and the right-hand side, all spots.
void build(const std::vector<SpotRows>& rows, const Eigen::Matrix3d& r_c0, Eigen::MatrixXd* a,
           Eigen::VectorXd* b) {
  a->resize(3 * rows.size(), 6);
  b->resize(3 * rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const SpotRows& s = rows[i];
    a->block<3, 3>(3 * i, 0) = s.proj;
    a->block<3, 3>(3 * i, 3) = -2.0 * s.proj * s.n * s.g.transpose();
    b->segment<3>(3 * i) = s.proj * (2.0 * s.c * s.n - r_c0 * s.q);
  }
}

// Least squares in the columns `cols` of x, the other columns held at their current values.
void solve_columns(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, const std::vector<int>& cols,
                   Eigen::Matrix<double, 6, 1>* x) {
  Eigen::VectorXd rhs = b;
  Eigen::MatrixXd sub(a.rows(), static_cast<Eigen::Index>(cols.size()));
  for (int j = 0; j < 6; ++j) {
    bool free = false;
    for (size_t k = 0; k < cols.size(); ++k)
      if (cols[k] == j) {
        sub.col(static_cast<Eigen::Index>(k)) = a.col(j);
        free = true;
      }
    if (!free) rhs -= a.col(j) * (*x)(j);
  }
  const Eigen::VectorXd sol = sub.colPivHouseholderQr().solve(rhs);
  for (size_t k = 0; k < cols.size(); ++k) (*x)(cols[k]) = sol(static_cast<Eigen::Index>(k));
}

}  // namespace

BaselineResult four_step_baseline(const std::vector<SpotObservation>& obs,
                                  const ExtrinsicsPrior& prior, int passes) {
  BaselineResult res;
  const geom::RigExtrinsics& design = prior.design;
  double s0 = 1.0;
  const Eigen::Vector3d n0 = design_normal(design, 0.0, 0.0, &s0);
  if (!(n0.z() < -1e-9)) {
    res.error = "four-step baseline: the design mirror does not face the LDV at PTU home";
    return res;
  }
  std::vector<SpotRows> rows;
  for (const SpotObservation& o : obs) {
    const auto p_cam = spot_point_in_camera(o);
    if (!p_cam) continue;
    SpotRows s;
    double si = 1.0;
    s.n = design_normal(design, o.ptu_pan_rad, o.ptu_tilt_rad, &si);
    const Eigen::Vector3d r = Eigen::Vector3d::UnitZ() - 2.0 * s.n.z() * s.n;
    s.proj = Eigen::Matrix3d::Identity() - r * r.transpose();
    s.c = si * s0 * prior.lens_to_mirror_m * n0.z();
    s.g = s.n - si * s0 * n0;
    s.q = geom::rot_pan(o.cam_pan_rad) * geom::rot_tilt(o.cam_tilt_rad) * *p_cam;
    rows.push_back(s);
  }
  if (rows.size() < 7) {
    res.error = "four-step baseline: needs at least 7 spots with a board plane, got " +
                std::to_string(rows.size());
    return res;
  }

  // Step 1: R_C0 as designed (the paper adjusts the camera to R_C0 = I), T_Cy and T_Uy as designed.
  Eigen::Matrix3d r_c0 = design.camera_r0;
  Eigen::Matrix<double, 6, 1> x;
  x << design.camera_t_in_ldv_m, design.ptu_t_in_ldv_m;
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
  // One pass of steps 2-4 is the paper's. A camera that is not perfectly adjusted biases step 2,
  // and step 4 alone cannot undo that, so the pass is repeated (each still linear) until the
  // estimate stops moving: the sub-steps are block coordinate descent on one least-squares
  // problem, and R_C0 and T_C are strongly coupled, so a handful of passes leaves it far from
  // that problem's minimum (session 1's 5 passes left 23 mrad on the home beam).
  for (int pass = 0; pass < passes; ++pass) {
    const Eigen::Matrix<double, 6, 1> x_before = x;
    const Eigen::Matrix3d r_before = r_c0;
    build(rows, r_c0, &a, &b);
    // Step 2: T_Cx, T_Cz, T_Ux as the paper does (T_Uz stays as designed: with d_U eliminated by
    // the pre-measured lens-to-mirror distance it is nearly unobservable here).
    solve_columns(a, b, {0, 2, 3}, &x);
    // Step 3: T_Cy, T_Uy with the others fixed.
    solve_columns(a, b, {1, 4}, &x);
    // Step 4: refine R_C0 with the translations fixed (small rotation about L's axes, linearised;
    // re-linearised a few times, each pass a linear solve).
    for (int it = 0; it < 5; ++it) {
      Eigen::MatrixXd ar(3 * rows.size(), 3);
      Eigen::VectorXd br(3 * rows.size());
      for (size_t i = 0; i < rows.size(); ++i) {
        const SpotRows& s = rows[i];
        const Eigen::Vector3d w = r_c0 * s.q;
        const Eigen::Vector3d base =
            s.proj * (x.head<3>() - 2.0 * s.n * s.g.dot(x.tail<3>()) - 2.0 * s.c * s.n + w);
        Eigen::Matrix3d wx;
        wx << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
        ar.block<3, 3>(3 * i, 0) = -s.proj * wx;  // d(base)/d(delta) for R_C0 <- exp(delta) R_C0
        br.segment<3>(3 * i) = -base;
      }
      const Eigen::Vector3d delta = ar.colPivHouseholderQr().solve(br);
      r_c0 = geom::rotation_from_axis_angle<double>(delta) * r_c0;
      if (delta.norm() < 1e-12) break;
    }
    res.passes = pass + 1;
    const double moved_m = (x - x_before).norm();
    const double turned_rad = Eigen::AngleAxisd(r_c0 * r_before.transpose()).angle();
    if (moved_m < 1e-9 && turned_rad < 1e-9) break;
  }

  res.rig = design;
  res.rig.camera_r0 = r_c0;
  res.rig.camera_t_in_ldv_m = x.head<3>();
  res.rig.ptu_t_in_ldv_m = x.tail<3>();
  res.rig.mirror_offset_in_ptu_m = s0 * (prior.lens_to_mirror_m * n0.z() - n0.dot(x.tail<3>()));
  res.residuals = residual_stats(res.rig, obs);
  return res;
}

}  // namespace ldv::calib
