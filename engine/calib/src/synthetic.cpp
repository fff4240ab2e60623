#include "ldv/calib/synthetic.h"

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/core.hpp>

#include "ldv/geometry/pointing.h"

namespace ldv::calib::synthetic {
namespace {

Eigen::Matrix3d small_rotation(std::mt19937& rng, double sigma) {
  std::normal_distribution<double> n01(0.0, 1.0);
  return geom::rotation_from_axis_angle<double>(Eigen::Vector3d(n01(rng), n01(rng), n01(rng)) *
                                                sigma);
}

double quantise(double a, double res) {
  return std::round(a / res) * res;
}

}  // namespace

int Setup::zoom_for_focal(double focal_px) const {
  const double t = std::log(focal_px / focal_min_px) / std::log(focal_max_px / focal_min_px);
  return static_cast<int>(std::lround(std::clamp(t, 0.0, 1.0) * zoom_max));
}

Setup make_setup(std::uint32_t seed, const Perturbation& p) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  Setup s;
  geom::RigExtrinsics& d = s.design;
  d.ptu_t_in_ldv_m = Eigen::Vector3d(0.0, 0.0, 0.15);
  d.ptu_r0 = geom::rot_pan(geom::deg_to_rad(-45.0));
  d.mirror_normal_in_ptu = Eigen::Vector3d(0, 0, -1);
  d.mirror_offset_in_ptu_m = 0.02;
  d.camera_r0 = geom::rot_pan(geom::deg_to_rad(90.0));
  d.camera_t_in_ldv_m = Eigen::Vector3d(0.0, 0.0, 1.15);

  geom::RigExtrinsics& t = s.truth;
  t = d;
  auto v3 = [&](double sigma) -> Eigen::Vector3d {
    return Eigen::Vector3d(n01(rng), n01(rng), n01(rng)) * sigma;
  };
  t.camera_r0 = small_rotation(rng, p.camera_r0_rad) * d.camera_r0;
  t.ptu_r0 = small_rotation(rng, p.ptu_r0_rad) * d.ptu_r0;
  t.mirror_normal_in_ptu =
      (small_rotation(rng, p.mirror_normal_rad) * d.mirror_normal_in_ptu).normalized();
  t.camera_t_in_ldv_m += v3(p.camera_t_m);
  t.ptu_t_in_ldv_m += v3(p.ptu_t_m);
  t.mirror_offset_in_ptu_m += n01(rng) * p.mirror_offset_m;

  s.prior.design = d;
  s.prior.lens_to_mirror_m = lens_to_mirror_at_home_m(t) + n01(rng) * s.lens_measure_sigma_m;
  s.prior.lens_to_mirror_sigma_m = 2.0 * s.lens_measure_sigma_m;

  // A PTZ zoom lens: focal length exponential in zoom, a little barrel distortion at wide angle.
  for (int i = 0; i <= 8; ++i) {
    geom::ZoomIntrinsics z;
    z.zoom_position = s.zoom_max * i / 8;
    const double f = s.focal_min_px * std::pow(s.focal_max_px / s.focal_min_px, i / 8.0);
    z.intrinsics.fx_px = f;
    z.intrinsics.fy_px = f * 1.001;
    z.intrinsics.cx_px = 319.5 + 2.0 * (1.0 - i / 8.0);
    z.intrinsics.cy_px = 239.5 - 1.5 * (1.0 - i / 8.0);
    z.intrinsics.k1 = -0.08 * (1.0 - i / 8.0);
    z.intrinsics.k2 = 0.0;
    s.intrinsics.add(z);
  }
  return s;
}

std::optional<Measurement> measure(const Setup& s, std::mt19937& rng, const Eigen::Vector3d& target,
                                   int zoom, const std::optional<Plane>& surface,
                                   const std::optional<geom::PanTilt>& camera) {
  const auto aim = geom::point_beam_at(s.truth, target);
  if (!aim) return std::nullopt;
  Measurement m;
  const double res = s.ptu_resolution_rad;
  m.ptu_pan_rad = quantise(aim->ptu.pan_rad, res);
  m.ptu_tilt_rad = quantise(aim->ptu.tilt_rad, res);
  std::uniform_real_distribution<double> half(-0.5 * res, 0.5 * res);
  const double pan = m.ptu_pan_rad + (s.ptu_pointing_error ? half(rng) : 0.0);
  const double tilt = m.ptu_tilt_rad + (s.ptu_pointing_error ? half(rng) : 0.0);
  const auto ray = geom::laser_ray(s.truth, pan, tilt);
  if (!ray) return std::nullopt;
  m.truth_distance_m = (target - ray->virtual_source_in_ldv).norm();
  if (surface) {
    const double den = surface->normal_in_ldv.dot(ray->direction_in_ldv);
    if (std::abs(den) < 1e-9) return std::nullopt;
    m.truth_distance_m =
        (surface->offset_m - surface->normal_in_ldv.dot(ray->virtual_source_in_ldv)) / den;
  }
  m.point_in_ldv = ray->virtual_source_in_ldv + m.truth_distance_m * ray->direction_in_ldv;
  const auto cam = camera ? camera
                          : geom::solve_pan_tilt_for_vector(
                                s.truth.camera_r0, Eigen::Vector3d::UnitZ(),
                                (m.point_in_ldv - s.truth.camera_t_in_ldv_m).normalized(), {});
  if (!cam) return std::nullopt;
  m.cam_pan_rad = cam->pan_rad;
  m.cam_tilt_rad = cam->tilt_rad;
  m.zoom_position = zoom;
  const geom::Intrinsics k = s.intrinsics.at(zoom);
  const auto px = geom::project(
      k, geom::ldv_from_camera(s.truth, m.cam_pan_rad, m.cam_tilt_rad).inverse() * m.point_in_ldv);
  if (!px || !geom::in_image(k, *px)) return std::nullopt;
  std::normal_distribution<double> noise(0.0, s.spot_noise_px);
  m.spot_px = *px + Eigen::Vector2d(noise(rng), noise(rng));
  return m;
}

Eigen::Vector3d random_target(const Setup& s, std::mt19937& rng, double distance_m,
                              double cone_rad) {
  const auto home = geom::laser_ray(s.truth, 0.0, 0.0);
  std::uniform_real_distribution<double> u(-cone_rad, cone_rad);
  const Eigen::Vector3d dir =
      (geom::rot_tilt(u(rng)) * geom::rot_pan(u(rng)) * home->direction_in_ldv).normalized();
  return home->virtual_source_in_ldv + distance_m * dir;
}

std::vector<SpotObservation> spot_observations(const Setup& s, std::mt19937& rng,
                                               const std::vector<double>& distances_m,
                                               int spots_per_side,
                                               std::vector<BoardObservation>* boards) {
  std::vector<SpotObservation> out;
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> tilt_u(-0.3, 0.3);
  const std::vector<cv::Point3f> obj = s.board.object_points();
  const double span_x = s.board.square_m * (s.board.inner_cols - 1);
  const double span_y = s.board.square_m * (s.board.inner_rows - 1);
  const Eigen::Vector3d board_centre_in_board(0.5 * span_x, 0.5 * span_y, 0.0);
  // Lateral placements as fractions of the distance: centre, left, right, up, down, diagonals
  // (a wide spread of PTU angles is what separates R_U0 from n_U).
  const double place[9][2] = {{0, 0},        {-0.4, 0},    {0.4, 0},     {0, -0.2},  {0, 0.2},
                              {-0.3, -0.15}, {0.3, -0.15}, {-0.3, 0.15}, {0.3, 0.15}};
  int board_id = 0;
  for (double dist : distances_m) {
    for (const auto& pl : place) {
      // Camera at design pan/tilt 0 looks along L's +X; place the board relative to that.
      const geom::Rigid3 ldv_from_cam0 = geom::ldv_from_camera(s.truth, 0.0, 0.0);
      const Eigen::Vector3d centre_in_ldv =
          ldv_from_cam0 * Eigen::Vector3d(pl[0] * dist, pl[1] * dist, dist);
      // Board faces the camera, turned by up to ~17 degrees about two axes.
      const Eigen::Vector3d to_cam = (s.truth.camera_t_in_ldv_m - centre_in_ldv).normalized();
      const Eigen::Matrix3d face =
          Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(0, 0, -1), to_cam).toRotationMatrix();
      const Eigen::Matrix3d ldv_from_board_r =
          face * geom::rot_pan(tilt_u(rng)) * geom::rot_tilt(tilt_u(rng));
      const Eigen::Vector3d ldv_from_board_t =
          centre_in_ldv - ldv_from_board_r * board_centre_in_board;
      // Camera turned to the board, zoomed so the board spans about half the image.
      const auto cam = geom::solve_pan_tilt_for_vector(
          s.truth.camera_r0, Eigen::Vector3d::UnitZ(),
          (centre_in_ldv - s.truth.camera_t_in_ldv_m).normalized(), {});
      if (!cam) continue;
      const double range = (centre_in_ldv - s.truth.camera_t_in_ldv_m).norm();
      const int zoom = s.zoom_for_focal(0.5 * 640.0 * range / span_x);
      const geom::Intrinsics k = s.intrinsics.at(zoom);
      const geom::Rigid3 cam_from_ldv =
          geom::ldv_from_camera(s.truth, cam->pan_rad, cam->tilt_rad).inverse();
      const geom::Rigid3 cam_from_board =
          cam_from_ldv * geom::Rigid3{ldv_from_board_r, ldv_from_board_t};
      std::vector<cv::Point2f> corners;
      bool visible = true;
      for (const cv::Point3f& p : obj) {
        const auto px = geom::project(k, cam_from_board * Eigen::Vector3d(p.x, p.y, p.z));
        if (!px || !geom::in_image(k, *px, 2.0)) {
          visible = false;
          break;
        }
        corners.emplace_back(static_cast<float>(px->x() + s.corner_noise_px * n01(rng)),
                             static_cast<float>(px->y() + s.corner_noise_px * n01(rng)));
      }
      if (!visible) continue;
      const auto pose = estimate_board_pose(corners, s.board, k);
      if (!pose) continue;
      if (boards) {
        BoardObservation b;
        b.board_id = board_id;
        b.cam_pan_rad = cam->pan_rad;
        b.cam_tilt_rad = cam->tilt_rad;
        b.zoom_position = zoom;
        b.intrinsics = k;
        for (size_t c = 0; c < corners.size(); ++c) {
          b.corners_px.emplace_back(corners[c].x, corners[c].y);
          b.corners_in_board_m.emplace_back(obj[c].x, obj[c].y, obj[c].z);
        }
        b.camera_from_board = pose->camera_from_board;
        b.reprojection_rms_px = pose->reprojection_rms_px;
        boards->push_back(b);
      }
      // Laser spots on a grid inside the corner area.
      const Eigen::Vector3d board_n_ldv = ldv_from_board_r.col(2);
      for (int i = 0; i < spots_per_side; ++i) {
        for (int j = 0; j < spots_per_side; ++j) {
          const double fx = (i + 0.5) / spots_per_side, fy = (j + 0.5) / spots_per_side;
          const Eigen::Vector3d target =
              ldv_from_board_r * Eigen::Vector3d(fx * span_x, fy * span_y, 0) + ldv_from_board_t;
          const auto aim = geom::point_beam_at(s.truth, target);
          if (!aim) continue;
          const double res = s.ptu_resolution_rad;
          SpotObservation o;
          o.board_id = board_id;
          o.ptu_pan_rad = quantise(aim->ptu.pan_rad, res);
          o.ptu_tilt_rad = quantise(aim->ptu.tilt_rad, res);
          std::uniform_real_distribution<double> half(-0.5 * res, 0.5 * res);
          const double pan = o.ptu_pan_rad + (s.ptu_pointing_error ? half(rng) : 0.0);
          const double tilt = o.ptu_tilt_rad + (s.ptu_pointing_error ? half(rng) : 0.0);
          const auto ray = geom::laser_ray(s.truth, pan, tilt);
          if (!ray) continue;
          const double den = board_n_ldv.dot(ray->direction_in_ldv);
          if (std::abs(den) < 1e-9) continue;
          const double tt = board_n_ldv.dot(ldv_from_board_t - ray->virtual_source_in_ldv) / den;
          const Eigen::Vector3d hit = ray->virtual_source_in_ldv + tt * ray->direction_in_ldv;
          const auto px = geom::project(k, cam_from_ldv * hit);
          if (!px || !geom::in_image(k, *px, 2.0)) continue;
          o.cam_pan_rad = cam->pan_rad;
          o.cam_tilt_rad = cam->tilt_rad;
          o.zoom_position = zoom;
          o.intrinsics = k;
          o.spot_px = *px + s.spot_noise_px * Eigen::Vector2d(n01(rng), n01(rng));
          o.board = pose->plane;
          out.push_back(o);
        }
      }
      ++board_id;
    }
  }
  return out;
}

}  // namespace ldv::calib::synthetic
