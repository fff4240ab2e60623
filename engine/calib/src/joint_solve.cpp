// The joint extrinsic solve (Ceres). This is the only translation unit that includes Ceres: it
// compiles slowly, so cost functions, the solve, the covariance and the gradient checks live here.
//
// Parameters: q_C0 and q_U0 (unit quaternions w,x,y,z on ceres::QuaternionManifold), T_C, T_U,
// n_U (on ceres::SphereManifold<3>) and d_U. The model is geom::laser_ray / pan_tilt_rotation
// evaluated on Jets, so calibration and measurement share one model.
#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>

#include "ldv/calib/extrinsics.h"

namespace ldv::calib {
namespace {

template <typename T>
Eigen::Matrix<T, 3, 3> quat_to_matrix(const T* q) {
  return Eigen::Quaternion<T>(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

template <typename T>
geom::RigExtrinsicsT<T> rig_from_params(const T* q_c0, const T* t_c, const T* q_u0, const T* t_u,
                                        const T* n_u, const T* d_u) {
  geom::RigExtrinsicsT<T> rig;
  rig.camera_r0 = quat_to_matrix(q_c0);
  rig.camera_t_in_ldv_m = Eigen::Matrix<T, 3, 1>(t_c[0], t_c[1], t_c[2]);
  rig.ptu_r0 = quat_to_matrix(q_u0);
  rig.ptu_t_in_ldv_m = Eigen::Matrix<T, 3, 1>(t_u[0], t_u[1], t_u[2]);
  rig.mirror_normal_in_ptu = Eigen::Matrix<T, 3, 1>(n_u[0], n_u[1], n_u[2]);
  rig.mirror_offset_in_ptu_m = d_u[0];
  return rig;
}

// The laser ray of the model, cut with the board plane (measured by the camera), projected into
// the camera and compared with the detected spot, in pixels over the detector's sigma. Pixel
// space is where the detection noise lives; the board plane carries the depth.
struct SpotReprojectionCost {
  double cam_pan, cam_tilt, ptu_pan, ptu_tilt;
  Eigen::Vector3d board_normal;
  double board_offset;
  double x_obs, y_obs;  // undistorted normalised coordinates of the detected spot
  double fx, fy, inv_sigma;

  template <typename T>
  bool operator()(const T* q_c0, const T* t_c, const T* q_u0, const T* t_u, const T* n_u,
                  const T* d_u, T* residual) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const geom::RigExtrinsicsT<T> rig = rig_from_params(q_c0, t_c, q_u0, t_u, n_u, d_u);
    geom::LaserRayT<T> ray;
    if (!geom::laser_ray<T>(rig, T(ptu_pan), T(ptu_tilt), &ray)) return false;
    const Eigen::Matrix<T, 3, 3> r_c =
        geom::pan_tilt_rotation<T>(rig.camera_r0, T(cam_pan), T(cam_tilt));
    const Vec3 origin = r_c.transpose() * (ray.virtual_source_in_ldv - rig.camera_t_in_ldv_m);
    const Vec3 dir = r_c.transpose() * ray.direction_in_ldv;
    const Vec3 nb = board_normal.cast<T>();
    const T den = nb.dot(dir);
    using std::abs;
    if (!(abs(den) > T(1e-12))) return false;
    const T t = (T(board_offset) - nb.dot(origin)) / den;
    const Vec3 x = origin + t * dir;
    if (!(x.z() > T(1e-6))) return false;
    residual[0] = T(fx * inv_sigma) * (x.x() / x.z() - T(x_obs));
    residual[1] = T(fy * inv_sigma) * (x.y() / x.z() - T(y_obs));
    return true;
  }
};

// The same reprojection with the board's pose a parameter too (bundle adjustment): the plane is
// the board's z = 0 plane of camera_from_board = (q_b, t_b).
struct SpotOnBoardCost {
  SpotReprojectionCost spot;
  template <typename T>
  bool operator()(const T* q_c0, const T* t_c, const T* q_u0, const T* t_u, const T* n_u,
                  const T* d_u, const T* q_b, const T* t_b, const T* f_scale, T* residual) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const geom::RigExtrinsicsT<T> rig = rig_from_params(q_c0, t_c, q_u0, t_u, n_u, d_u);
    geom::LaserRayT<T> ray;
    if (!geom::laser_ray<T>(rig, T(spot.ptu_pan), T(spot.ptu_tilt), &ray)) return false;
    const Eigen::Matrix<T, 3, 3> r_c =
        geom::pan_tilt_rotation<T>(rig.camera_r0, T(spot.cam_pan), T(spot.cam_tilt));
    const Vec3 origin = r_c.transpose() * (ray.virtual_source_in_ldv - rig.camera_t_in_ldv_m);
    const Vec3 dir = r_c.transpose() * ray.direction_in_ldv;
    const Vec3 nb = quat_to_matrix(q_b).col(2);
    const Vec3 tb(t_b[0], t_b[1], t_b[2]);
    const T den = nb.dot(dir);
    using std::abs;
    if (!(abs(den) > T(1e-12))) return false;
    const T t = (nb.dot(tb) - nb.dot(origin)) / den;
    const Vec3 x = origin + t * dir;
    if (!(x.z() > T(1e-6))) return false;
    residual[0] = T(spot.fx * spot.inv_sigma) * (f_scale[0] * x.x() / x.z() - T(spot.x_obs));
    residual[1] = T(spot.fy * spot.inv_sigma) * (f_scale[0] * x.y() / x.z() - T(spot.y_obs));
    return true;
  }
};

// One checkerboard corner reprojected through the board pose (q_b, t_b) with the zoom's
// intrinsics, its focal length times f_scale (compared in the undistorted coordinates of the
// calibrated intrinsics, scaled to pixels; exact for the scale when distortion is small, as it
// is at the zooms that see a board 3-12 m away).
struct BoardCornerCost {
  Eigen::Vector3d corner_in_board;
  double x_obs, y_obs, fx, fy, inv_sigma;
  template <typename T>
  bool operator()(const T* q_b, const T* t_b, const T* f_scale, T* residual) const {
    const Eigen::Matrix<T, 3, 1> x = quat_to_matrix(q_b) * corner_in_board.cast<T>() +
                                     Eigen::Matrix<T, 3, 1>(t_b[0], t_b[1], t_b[2]);
    if (!(x.z() > T(1e-6))) return false;
    residual[0] = T(fx * inv_sigma) * (f_scale[0] * x.x() / x.z() - T(x_obs));
    residual[1] = T(fy * inv_sigma) * (f_scale[0] * x.y() / x.z() - T(y_obs));
    return true;
  }
};

// The intrinsics calibration's focal length as a prior on the scale (1 +- sigma).
struct FocalScalePrior {
  double inv_sigma;
  template <typename T>
  bool operator()(const T* f_scale, T* residual) const {
    residual[0] = (f_scale[0] - T(1.0)) * T(inv_sigma);
    return true;
  }
};

// Gauge along +Z: the pre-measured lens-to-mirror distance at PTU home.
struct LensToMirrorPrior {
  double measured_m, inv_sigma;
  template <typename T>
  bool operator()(const T* q_u0, const T* t_u, const T* n_u, const T* d_u, T* residual) const {
    geom::RigExtrinsicsT<T> rig;
    rig.ptu_r0 = quat_to_matrix(q_u0);
    rig.ptu_t_in_ldv_m = Eigen::Matrix<T, 3, 1>(t_u[0], t_u[1], t_u[2]);
    rig.mirror_normal_in_ptu = Eigen::Matrix<T, 3, 1>(n_u[0], n_u[1], n_u[2]);
    rig.mirror_offset_in_ptu_m = d_u[0];
    geom::LaserRayT<T> ray;
    if (!geom::laser_ray<T>(rig, T(0), T(0), &ray)) return false;
    residual[0] = (ray.lens_to_mirror_m - T(measured_m)) * T(inv_sigma);
    return true;
  }
};

// Gauge about +Z: the roll of R_U0 about L's Z relative to the design, held at zero.
struct RollGauge {
  Eigen::Quaterniond design_conj;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* q_u0, T* residual) const {
    const Eigen::Quaternion<T> q(q_u0[0], q_u0[1], q_u0[2], q_u0[3]);
    const Eigen::Quaternion<T> rel = q.normalized() * design_conj.cast<T>();
    const T wxyz[4] = {rel.w(), rel.x(), rel.y(), rel.z()};
    T aa[3];
    ceres::QuaternionToAngleAxis(wxyz, aa);
    residual[0] = aa[2] * T(inv_sigma);
    return true;
  }
};

constexpr double kRollGaugeSigmaRad = 1e-7;

struct Params {
  double q_c0[4], t_c[3], q_u0[4], t_u[3], n_u[3], d_u[1];

  explicit Params(const geom::RigExtrinsics& rig) {
    set_quat(q_c0, rig.camera_r0);
    set_quat(q_u0, rig.ptu_r0);
    for (int i = 0; i < 3; ++i) {
      t_c[i] = rig.camera_t_in_ldv_m[i];
      t_u[i] = rig.ptu_t_in_ldv_m[i];
      n_u[i] = rig.mirror_normal_in_ptu.normalized()[i];
    }
    d_u[0] = rig.mirror_offset_in_ptu_m;
  }
  static void set_quat(double* q, const Eigen::Matrix3d& r) {
    const Eigen::Quaterniond e(r);
    q[0] = e.w();
    q[1] = e.x();
    q[2] = e.y();
    q[3] = e.z();
  }
  geom::RigExtrinsics rig() const {
    geom::RigExtrinsics r = rig_from_params<double>(q_c0, t_c, q_u0, t_u, n_u, d_u);
    r.mirror_normal_in_ptu.normalize();
    return r;
  }
};

SpotReprojectionCost spot_functor(const SpotObservation& o, double sigma_px) {
  const Eigen::Vector3d u = geom::unproject(o.intrinsics, o.spot_px);
  return SpotReprojectionCost{
      o.cam_pan_rad,    o.cam_tilt_rad, o.ptu_pan_rad, o.ptu_tilt_rad,     o.board.normal_in_camera,
      o.board.offset_m, u.x() / u.z(),  u.y() / u.z(), o.intrinsics.fx_px, o.intrinsics.fy_px,
      1.0 / sigma_px};
}

ceres::CostFunction* make_spot_cost(const SpotObservation& o, double sigma_px) {
  return new ceres::AutoDiffCostFunction<SpotReprojectionCost, 2, 4, 3, 4, 3, 3, 1>(
      new SpotReprojectionCost(spot_functor(o, sigma_px)));
}

ceres::CostFunction* make_spot_on_board_cost(const SpotObservation& o, double sigma_px) {
  return new ceres::AutoDiffCostFunction<SpotOnBoardCost, 2, 4, 3, 4, 3, 3, 1, 4, 3, 1>(
      new SpotOnBoardCost{spot_functor(o, sigma_px)});
}

ceres::CostFunction* make_corner_cost(const BoardObservation& b, size_t i, double sigma_px) {
  const Eigen::Vector3d u = geom::unproject(b.intrinsics, b.corners_px[i]);
  return new ceres::AutoDiffCostFunction<BoardCornerCost, 2, 4, 3, 1>(
      new BoardCornerCost{b.corners_in_board_m[i], u.x() / u.z(), u.y() / u.z(), b.intrinsics.fx_px,
                          b.intrinsics.fy_px, 1.0 / sigma_px});
}

// Per-axis corner sigma of a board: its solvePnP rms (2D) over the 2N - 6 degrees of freedom.
double corner_sigma(const BoardObservation& b, double fixed_px) {
  if (fixed_px > 0.0) return fixed_px;
  const double n = static_cast<double>(b.corners_px.size());
  const double s = n > 3.0 ? b.reprojection_rms_px * std::sqrt(n / (2.0 * n - 6.0)) : 0.0;
  return std::max(0.02, s);
}

// A board pose as Ceres parameters (camera_from_board).
struct BoardParams {
  double q[4], t[3];
  explicit BoardParams(const geom::Rigid3& p) {
    Params::set_quat(q, p.rotation);
    for (int i = 0; i < 3; ++i) t[i] = p.translation[i];
  }
  geom::Rigid3 pose() const { return {quat_to_matrix(q), Eigen::Vector3d(t[0], t[1], t[2])}; }
};

ceres::CostFunction* make_focal_prior(double sigma) {
  return new ceres::AutoDiffCostFunction<FocalScalePrior, 1, 1>(new FocalScalePrior{1.0 / sigma});
}

bool board_usable(const BoardObservation& b) {
  return b.corners_px.size() >= 4 && b.corners_px.size() == b.corners_in_board_m.size();
}

ceres::CostFunction* make_lens_prior(const ExtrinsicsPrior& prior) {
  return new ceres::AutoDiffCostFunction<LensToMirrorPrior, 1, 4, 3, 3, 1>(
      new LensToMirrorPrior{prior.lens_to_mirror_m, 1.0 / prior.lens_to_mirror_sigma_m});
}

ceres::CostFunction* make_roll_gauge(const ExtrinsicsPrior& prior) {
  return new ceres::AutoDiffCostFunction<RollGauge, 1, 4>(
      new RollGauge{Eigen::Quaterniond(prior.design.ptu_r0).conjugate(), 1.0 / kRollGaugeSigmaRad});
}

Eigen::Vector3d sqrt_diag3(const double* c) {  // row-major 3x3
  return Eigen::Vector3d(std::sqrt(std::max(0.0, c[0])), std::sqrt(std::max(0.0, c[4])),
                         std::sqrt(std::max(0.0, c[8])));
}

// Covariance of the estimate (tangent spaces). QuaternionManifold's tangent is half the rotation
// vector (Plus(q, d) = [cos|d|, sin|d| d/|d|] q), hence the factor 2 for angles.
ExtrinsicsUncertainty covariance(ceres::Problem& problem, Params& p, bool mirror_free) {
  ExtrinsicsUncertainty u;
  ceres::Covariance::Options opt;
  opt.algorithm_type = ceres::DENSE_SVD;
  opt.null_space_rank = 0;
  ceres::Covariance cov(opt);
  std::vector<const double*> blocks = {p.q_c0, p.t_c, p.t_u, p.d_u};
  if (mirror_free) {
    blocks.push_back(p.q_u0);
    blocks.push_back(p.n_u);
  }
  if (!cov.Compute(blocks, &problem)) {
    u.error = "covariance: Jacobian rank deficient (a gauge or an unexcited parameter)";
    return u;
  }
  double c3[9];
  cov.GetCovarianceBlockInTangentSpace(p.q_c0, p.q_c0, c3);
  u.camera_r0_rad = 2.0 * sqrt_diag3(c3);
  cov.GetCovarianceBlockInTangentSpace(p.t_c, p.t_c, c3);
  u.camera_t_m = sqrt_diag3(c3);
  cov.GetCovarianceBlockInTangentSpace(p.t_u, p.t_u, c3);
  u.ptu_t_m = sqrt_diag3(c3);
  double c1 = 0.0;
  cov.GetCovarianceBlockInTangentSpace(p.d_u, p.d_u, &c1);
  u.mirror_offset_m = std::sqrt(std::max(0.0, c1));
  if (mirror_free) {
    cov.GetCovarianceBlockInTangentSpace(p.q_u0, p.q_u0, c3);
    u.ptu_r0_rad = 2.0 * sqrt_diag3(c3);
    double c2[4];
    cov.GetCovarianceBlockInTangentSpace(p.n_u, p.n_u, c2);
    u.mirror_normal_rad =
        Eigen::Vector2d(std::sqrt(std::max(0.0, c2[0])), std::sqrt(std::max(0.0, c2[3])));
  }
  // Lens-to-mirror distance: propagate through a numerical Jacobian in the tangent spaces of
  // (T_U, d_U[, q_U0, n_U]).
  {
    std::vector<const double*> lb = {p.t_u, p.d_u};
    if (mirror_free) {
      lb.push_back(p.q_u0);
      lb.push_back(p.n_u);
    }
    Eigen::MatrixXd full;
    const int dim = mirror_free ? 3 + 1 + 3 + 2 : 4;
    full.resize(dim, dim);
    if (cov.GetCovarianceMatrixInTangentSpace(lb, full.data())) {
      full.transposeInPlace();  // row-major from Ceres; symmetric anyway
      Eigen::RowVectorXd jac(dim);
      const double h = 1e-7;
      const ceres::QuaternionManifold qm;
      const ceres::SphereManifold<3> sm;
      for (int k = 0; k < dim; ++k) {
        double val[2];
        for (int s = 0; s < 2; ++s) {
          Params q = p;
          const double step = s == 0 ? h : -h;
          if (k < 3) {
            q.t_u[k] += step;
          } else if (k == 3) {
            q.d_u[0] += step;
          } else if (k < 7) {
            double d[3] = {0, 0, 0};
            d[k - 4] = step;
            qm.Plus(p.q_u0, d, q.q_u0);
          } else {
            double d[2] = {0, 0};
            d[k - 7] = step;
            sm.Plus(p.n_u, d, q.n_u);
          }
          val[s] = lens_to_mirror_at_home_m(q.rig());
        }
        jac(k) = (val[0] - val[1]) / (2.0 * h);
      }
      u.lens_to_mirror_m = std::sqrt(std::max(0.0, double(jac * full * jac.transpose())));
    }
  }
  u.valid = true;
  return u;
}

}  // namespace

JointResult solve_joint(const std::vector<SpotObservation>& obs, const ExtrinsicsPrior& prior,
                        const geom::RigExtrinsics& initial, const JointOptions& options,
                        const std::vector<BoardObservation>& boards) {
  JointResult res;
  if (obs.size() < 8) {
    res.error =
        "joint solve: needs at least 8 spots (15 unknowns), got " + std::to_string(obs.size());
    return res;
  }
  if (!(options.spot_sigma_px > 0.0) || !(prior.lens_to_mirror_sigma_m > 0.0)) {
    res.error = "joint solve: sigmas must be positive";
    return res;
  }
  Params p(initial);
  ceres::Problem problem;
  // Board poses as parameters (one block pair per placement that has spots and corners).
  std::vector<BoardParams> bp;
  std::vector<int> board_index;  // by position in `boards`: index into bp or -1
  bp.reserve(boards.size());
  for (const BoardObservation& b : boards) {
    const bool has_spots = std::any_of(
        obs.begin(), obs.end(), [&](const SpotObservation& o) { return o.board_id == b.board_id; });
    if (options.refine_boards && board_usable(b) && has_spots) {
      board_index.push_back(static_cast<int>(bp.size()));
      bp.emplace_back(b.camera_from_board);
    } else {
      board_index.push_back(-1);
    }
  }
  // One focal scale per zoom that saw a board (std::deque-like stable storage: reserved).
  std::vector<std::pair<int, double>> scales;
  scales.reserve(boards.size());
  for (size_t i = 0; i < boards.size(); ++i) {
    if (board_index[i] < 0) continue;
    const int z = boards[i].zoom_position;
    if (std::none_of(scales.begin(), scales.end(), [z](const auto& e) { return e.first == z; }))
      scales.emplace_back(z, 1.0);
  }
  auto scale_of = [&](int zoom) -> double* {
    for (auto& e : scales)
      if (e.first == zoom) return &e.second;
    return nullptr;
  };
  auto params_of = [&](int board_id) -> BoardParams* {
    for (size_t i = 0; i < boards.size(); ++i)
      if (boards[i].board_id == board_id && board_index[i] >= 0) return &bp[board_index[i]];
    return nullptr;
  };
  for (size_t i = 0; i < boards.size(); ++i) {
    if (board_index[i] < 0) continue;
    BoardParams& b = bp[board_index[i]];
    const double sigma = corner_sigma(boards[i], options.corner_sigma_px);
    double* fs = scale_of(boards[i].zoom_position);
    for (size_t c = 0; c < boards[i].corners_px.size(); ++c) {
      problem.AddResidualBlock(make_corner_cost(boards[i], c, sigma), nullptr, b.q, b.t, fs);
    }
    problem.SetManifold(b.q, new ceres::QuaternionManifold);
  }
  int used = 0;
  for (const SpotObservation& o : obs) {
    if (!geom::laser_ray(initial, o.ptu_pan_rad, o.ptu_tilt_rad)) continue;
    BoardParams* b = params_of(o.board_id);
    double* fs = b ? scale_of(o.zoom_position) : nullptr;
    if (b && fs) {
      problem.AddResidualBlock(make_spot_on_board_cost(o, options.spot_sigma_px),
                               new ceres::HuberLoss(options.huber_sigmas), p.q_c0, p.t_c, p.q_u0,
                               p.t_u, p.n_u, p.d_u, b->q, b->t, fs);
    } else {
      problem.AddResidualBlock(make_spot_cost(o, options.spot_sigma_px),
                               new ceres::HuberLoss(options.huber_sigmas), p.q_c0, p.t_c, p.q_u0,
                               p.t_u, p.n_u, p.d_u);
    }
    ++used;
  }
  if (used < 8) {
    res.error = "joint solve: the initial rig misses the mirror for most spots";
    return res;
  }
  for (auto& e : scales) {
    if (options.refine_focal && options.focal_scale_sigma > 0.0) {
      problem.AddResidualBlock(make_focal_prior(options.focal_scale_sigma), nullptr, &e.second);
    } else if (problem.HasParameterBlock(&e.second)) {
      problem.SetParameterBlockConstant(&e.second);
    }
  }
  problem.AddResidualBlock(make_lens_prior(prior), nullptr, p.q_u0, p.t_u, p.n_u, p.d_u);
  problem.AddResidualBlock(make_roll_gauge(prior), nullptr, p.q_u0);
  problem.SetManifold(p.q_c0, new ceres::QuaternionManifold);
  problem.SetManifold(p.q_u0, new ceres::QuaternionManifold);
  problem.SetManifold(p.n_u, new ceres::SphereManifold<3>);
  if (options.fix_mirror) {
    problem.SetParameterBlockConstant(p.q_u0);
    problem.SetParameterBlockConstant(p.n_u);
  }

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  res.solver_report = summary.BriefReport();
  res.iterations = static_cast<int>(summary.iterations.size());
  res.initial_cost = summary.initial_cost;
  res.final_cost = summary.final_cost;
  if (!summary.IsSolutionUsable()) {
    res.error = "joint solve: Ceres failed: " + summary.message;
    return res;
  }
  res.rig = p.rig();
  res.focal_scales = scales;
  // The spots on their boards as the solve left them.
  std::vector<SpotObservation> refined = obs;
  for (size_t i = 0; i < boards.size(); ++i) {
    BoardObservation b = boards[i];
    if (board_index[i] >= 0) {
      b.camera_from_board = bp[board_index[i]].pose();
      const BoardPlane plane = board_plane(b.camera_from_board);
      for (SpotObservation& o : refined)
        if (o.board_id == b.board_id) o.board = plane;
    }
    res.boards.push_back(b);
  }
  res.residuals = residual_stats(res.rig, refined);
  if (options.compute_covariance) {
    res.uncertainty = covariance(problem, p, !options.fix_mirror);
  }
  return res;
}

std::vector<GradientCheckEntry> check_cost_gradients(const std::vector<SpotObservation>& obs,
                                                     const ExtrinsicsPrior& prior,
                                                     const geom::RigExtrinsics& at,
                                                     int max_observations,
                                                     double relative_precision,
                                                     const std::vector<BoardObservation>& boards) {
  std::vector<GradientCheckEntry> out;
  Params p(at);
  const ceres::QuaternionManifold quat;
  const ceres::SphereManifold<3> sphere;
  // The checker uses Ridders' method, whose first step is 32x the initial relative step: the
  // default (1e-2) would turn the rig by tens of degrees and put the board behind the camera.
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-4;
  auto probe = [&](const std::string& name, const ceres::CostFunction& cost,
                   const std::vector<const ceres::Manifold*>& manifolds,
                   std::vector<const double*> blocks) {
    ceres::GradientChecker checker(&cost, &manifolds, nd);
    ceres::GradientChecker::ProbeResults r;
    GradientCheckEntry e;
    e.cost = name;
    e.ok = checker.Probe(blocks.data(), relative_precision, &r);
    e.max_relative_error = r.maximum_relative_error;
    if (!e.ok) {
      e.log = r.error_log;
    }
    out.push_back(e);
  };
  const int n = std::min<int>(max_observations, static_cast<int>(obs.size()));
  for (int i = 0; i < n; ++i) {
    std::unique_ptr<ceres::CostFunction> c(make_spot_cost(obs[i], 0.3));
    probe("spot_reprojection", *c, {&quat, nullptr, &quat, nullptr, &sphere, nullptr},
          {p.q_c0, p.t_c, p.q_u0, p.t_u, p.n_u, p.d_u});
  }
  // The bundle-adjustment costs: spots through a board pose parameter, and the board's corners.
  for (const BoardObservation& b : boards) {
    if (!board_usable(b)) continue;
    BoardParams bpar(b.camera_from_board);
    double fs[1] = {1.002};
    int done = 0;
    for (int i = 0; i < static_cast<int>(obs.size()) && done < n; ++i) {
      if (obs[i].board_id != b.board_id) continue;
      std::unique_ptr<ceres::CostFunction> c(make_spot_on_board_cost(obs[i], 0.3));
      probe("spot_on_board", *c,
            {&quat, nullptr, &quat, nullptr, &sphere, nullptr, &quat, nullptr, nullptr},
            {p.q_c0, p.t_c, p.q_u0, p.t_u, p.n_u, p.d_u, bpar.q, bpar.t, fs});
      ++done;
    }
    for (size_t i = 0; i < b.corners_px.size() && static_cast<int>(i) < n; ++i) {
      std::unique_ptr<ceres::CostFunction> c(make_corner_cost(b, i, 0.1));
      probe("board_corner", *c, {&quat, nullptr, nullptr}, {bpar.q, bpar.t, fs});
    }
  }
  if (!boards.empty()) {
    std::unique_ptr<ceres::CostFunction> c(make_focal_prior(1.0));
    double fs[1] = {1.002};
    probe("focal_scale_prior", *c, {nullptr}, {fs});
  }
  {
    std::unique_ptr<ceres::CostFunction> c(make_lens_prior(prior));
    probe("lens_to_mirror_prior", *c, {&quat, nullptr, &sphere, nullptr},
          {p.q_u0, p.t_u, p.n_u, p.d_u});
  }
  {
    // The gauge residual is scaled by 1/1e-7; probe it at unit scale so the relative precision
    // means the same as for the others.
    ExtrinsicsPrior unit = prior;
    std::unique_ptr<ceres::CostFunction> c(new ceres::AutoDiffCostFunction<RollGauge, 1, 4>(
        new RollGauge{Eigen::Quaterniond(unit.design.ptu_r0).conjugate(), 1.0}));
    probe("roll_gauge", *c, {&quat}, {p.q_u0});
  }
  return out;
}

}  // namespace ldv::calib
