#include "ldv/control/pointing.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <tuple>

namespace ldv::control {
namespace {

using geom::PanTilt;

Eigen::Vector3d camera_axis_in_ldv(const geom::RigExtrinsics& rig, const CameraPose& cam) {
  return geom::ldv_from_camera(rig, cam.pan_rad, cam.tilt_rad).rotation.col(2);
}

// Range along `ray` of the point with camera depth z (the fronto-parallel local surface).
double range_for_depth(const geom::Ray3& ray, const Eigen::Vector3d& axis, double z) {
  const double c = ray.direction.dot(axis);
  return c > 1e-9 ? z / c : z;
}

// f / range under which a laser spot is faint (about 70 grey levels x pixels in the image).
constexpr double kFaintFocalPerRange = 25.0;
// A faint spot's single-pair estimate farther from the destination than this fraction of the
// tolerance is checked on a neighbouring count pair (speckle; point_model).
constexpr double kConfirmFraction = 0.5;

double inverse_middle(double lo, double hi) {
  return 2.0 / (1.0 / lo + 1.0 / hi);
}

double quantise(double angle, double res) {
  return res > 0 ? std::round(angle / res) * res : angle;
}

// Among the count pairs around `ideal`, the one the model predicts closest to `aim_px` when the
// beam lands at camera depth z.
PanTilt best_quantised(const geom::RigExtrinsics& rig, const CameraPose& cam, PanTilt ideal,
                       PanTilt res, double z, const Eigen::Vector2d& aim_px) {
  if (!(res.pan_rad > 0) || !(res.tilt_rad > 0)) return ideal;
  PanTilt best{quantise(ideal.pan_rad, res.pan_rad), quantise(ideal.tilt_rad, res.tilt_rad)};
  double best_err = 1e18;
  const double p0 = std::floor(ideal.pan_rad / res.pan_rad);
  const double t0 = std::floor(ideal.tilt_rad / res.tilt_rad);
  for (int dp = -1; dp <= 2; ++dp) {
    for (int dt = -1; dt <= 2; ++dt) {
      const PanTilt c{(p0 + dp) * res.pan_rad, (t0 + dt) * res.tilt_rad};
      const auto px = predict_spot_px(rig, cam, c, z);
      if (!px) continue;
      const double e = (*px - aim_px).norm();
      if (e < best_err) best_err = e, best = c;
    }
  }
  return best;
}

struct Observation {
  PanTilt ptu;
  std::optional<Eigen::Vector2d> spot;
  std::optional<geom::Triangulation> tri;
  geom::EpipolarSegment segment;
};

Result<Observation> observe(PointingPlant& plant, const geom::RigExtrinsics& rig,
                            const CameraPose& cam, const PointingRequest& req, int retries,
                            std::stop_token stop) {
  Observation o;
  auto pos = plant.ptu_position();
  if (!pos) return pos.status();
  o.ptu = *pos;
  o.segment = geom::epipolar_segment(rig, cam.intrinsics, cam.pan_rad, cam.tilt_rad, o.ptu.pan_rad,
                                     o.ptu.tilt_rad, req.near_m, req.far_m, 96);
  for (int attempt = 0; attempt <= retries; ++attempt) {
    if (stop.stop_requested()) return Status(StatusCode::cancelled, "pointing cancelled");
    auto spot = plant.find_spot(o.segment, stop);
    if (spot) {
      o.spot = *spot;
      break;
    }
    if (spot.status().code() == StatusCode::cancelled) return spot.status();
  }
  if (o.spot)
    o.tri = geom::triangulate_spot(rig, cam.intrinsics, cam.pan_rad, cam.tilt_rad, o.ptu.pan_rad,
                                   o.ptu.tilt_rad, *o.spot);
  return o;
}

void record(PointingOutcome& out, const Observation& o, double aim_range_m,
            const Eigen::Vector2d& dest) {
  PointingIteration it;
  it.ptu = o.ptu;
  it.aim_range_m = aim_range_m;
  it.spot_px = o.spot;
  if (o.tri) it.distance_m = o.tri->distance_m;
  if (o.spot) it.error_px = (*o.spot - dest).norm();
  out.history.push_back(it);
  out.ptu = o.ptu;
  if (o.spot) {
    out.spot_px = o.spot;
    out.final_error_px = it.error_px;
  }
  if (o.tri) out.spot = o.tri;
}

// Ranges to refocus for when no spot was seen with the LDV focused at `tried_m`: halving from
// the far end of the scene, skipping those within a factor 1.5 of the range already tried.
// Only ranges of 20 m and more: a nearer spot is bright enough to be found at almost any focus
// (and each look that finds nothing costs the plant's long frame average, ~1.2 s).
std::vector<double> refocus_ranges(const PointingRequest& req, double tried_m) {
  std::vector<double> out;
  for (double r = req.far_m; r >= std::max(req.near_m, 20.0); r *= 0.5) {
    if (r < 1.5 * tried_m && r > tried_m / 1.5) continue;
    out.push_back(r);
  }
  return out;
}

// Last stage on a slanted or grazing wall, where one PTU count moves the spot by pixels and the
// fronto-parallel model picks the wrong neighbour: the spots measured near the destination fit
// an affine map from PTU counts to pixels (exact for a plane over a few counts), and the count
// pair it predicts closest to the destination, not tried yet, is the next command. Needs three
// non-collinear spots within 12 px; empty otherwise.
// On a depth edge the spots near the destination fall on two surfaces: only those on the surface
// of the spot closest to the destination (triangulated distance within 3 %) enter the fit, so
// the map is the destination's side of the edge.
struct SeenSpot {
  PanTilt first;            // PTU
  Eigen::Vector2d second;   // spot pixel
  double distance_m = 0.0;  // triangulated
};

std::optional<PanTilt> local_count_search(const std::vector<SeenSpot>& seen,
                                          const Eigen::Vector2d& dest, PanTilt res, double tol_px) {
  if (!(res.pan_rad > 0) || !(res.tilt_rad > 0)) return std::nullopt;
  const SeenSpot* closest = nullptr;
  for (const auto& o : seen)
    if (!closest || (o.second - dest).norm() < (closest->second - dest).norm()) closest = &o;
  std::vector<const SeenSpot*> near;
  for (const auto& o : seen)
    if ((o.second - dest).norm() < 12.0 &&
        std::abs(o.distance_m - closest->distance_m) < 0.03 * closest->distance_m)
      near.push_back(&o);
  if (near.size() < 3) return std::nullopt;
  // Least squares: spot = A [pan_count, tilt_count] + b, counts relative to the last spot's.
  const PanTilt ref = near.back()->first;
  Eigen::MatrixXd m(static_cast<Eigen::Index>(near.size()), 3);
  Eigen::MatrixXd y(static_cast<Eigen::Index>(near.size()), 2);
  for (std::size_t i = 0; i < near.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    m(r, 0) = std::round((near[i]->first.pan_rad - ref.pan_rad) / res.pan_rad);
    m(r, 1) = std::round((near[i]->first.tilt_rad - ref.tilt_rad) / res.tilt_rad);
    m(r, 2) = 1.0;
    y.row(r) = near[i]->second.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto sv = svd.singularValues();
  if (sv(2) < 0.3 * std::max(1.0, sv(0) / 10.0)) return std::nullopt;  // collinear or repeated
  const Eigen::MatrixXd coef = svd.solve(y);                           // 3 x 2
  const Eigen::Matrix2d a = coef.topRows(2).transpose();
  const Eigen::Vector2d b = coef.row(2).transpose();
  if (std::abs(a.determinant()) < 1e-6) return std::nullopt;
  const Eigen::Vector2d ideal = a.inverse() * (dest - b);
  if (ideal.norm() > 8.0) return std::nullopt;  // extrapolating too far: let the model aim
  std::optional<PanTilt> best;
  double best_e = 1e18;
  for (int dp = -2; dp <= 2; ++dp) {
    for (int dt = -2; dt <= 2; ++dt) {
      const Eigen::Vector2d c(std::round(ideal.x()) + dp, std::round(ideal.y()) + dt);
      bool tried = false;
      for (std::size_t i = 0; i < near.size() && !tried; ++i)
        tried = std::abs(m(static_cast<Eigen::Index>(i), 0) - c.x()) < 0.5 &&
                std::abs(m(static_cast<Eigen::Index>(i), 1) - c.y()) < 0.5;
      if (tried) continue;
      const double e = (a * c + b - dest).norm();
      if (e < best_e) {
        best_e = e;
        best = PanTilt{ref.pan_rad + c.x() * res.pan_rad, ref.tilt_rad + c.y() * res.tilt_rad};
      }
    }
  }
  if (!best || best_e > 2.0 * tol_px) return std::nullopt;
  return best;
}

}  // namespace

std::optional<Eigen::Vector2d> predict_spot_px(const geom::RigExtrinsics& rig,
                                               const CameraPose& cam, PanTilt ptu,
                                               double camera_depth_m) {
  const auto ray = geom::laser_ray(rig, ptu.pan_rad, ptu.tilt_rad);
  if (!ray) return std::nullopt;
  const geom::Rigid3 ldv_from_cam = geom::ldv_from_camera(rig, cam.pan_rad, cam.tilt_rad);
  const Eigen::Vector3d axis = ldv_from_cam.rotation.col(2);
  const double denom = ray->direction_in_ldv.dot(axis);
  if (std::abs(denom) < 1e-9) return std::nullopt;
  const double t =
      (camera_depth_m - (ray->virtual_source_in_ldv - ldv_from_cam.translation).dot(axis)) / denom;
  if (!(t > 0)) return std::nullopt;
  const Eigen::Vector3d p = ray->virtual_source_in_ldv + t * ray->direction_in_ldv;
  return geom::project(cam.intrinsics, ldv_from_cam.inverse() * p);
}

double baseline_m(const geom::RigExtrinsics& rig, PanTilt ptu) {
  const auto ray = geom::laser_ray(rig, ptu.pan_rad, ptu.tilt_rad);
  if (!ray) return (rig.camera_t_in_ldv_m - rig.ptu_t_in_ldv_m).norm();
  return (rig.camera_t_in_ldv_m - ray->virtual_source_in_ldv).norm();
}

PointingOutcome point_model(PointingPlant& plant, const geom::RigCalibration& calib, Clock& clock,
                            const PointingRequest& req, const ModelPointingOptions& opt,
                            std::stop_token stop) {
  PointingOutcome out;
  const double t_start = clock.now_s();
  const geom::RigExtrinsics& rig = calib.extrinsics;
  const CameraPose& cam = req.camera;
  const Eigen::Vector3d axis = camera_axis_in_ldv(rig, cam);
  const auto ray_for = [&](const Eigen::Vector2d& px) {
    return geom::camera_ray_in_ldv(rig, cam.intrinsics, cam.pan_rad, cam.tilt_rad, px);
  };
  double lo = req.near_m, hi = req.far_m;
  // The distance of the spot that set each bracket end (none for the request's own ends).
  std::optional<double> lo_distance_m, hi_distance_m;
  double range = req.range_guess_m.value_or(std::sqrt(req.near_m * req.far_m));
  range = std::clamp(range, lo, hi);
  Eigen::Vector2d aim_px = req.destination_px;  // shifted to absorb calibration error
  auto hint = plant.ptu_position();
  PanTilt current = hint ? *hint : PanTilt{};
  int lost = 0;
  std::vector<SeenSpot> seen;  // (PTU, spot, distance) of every observation
  const PanTilt res = plant.ptu_resolution();
  // Every count pair looked at, with the sum of its spots: repeated looks at one pair average the
  // detection noise (a faint far spot's centroid scatters by a few tenths of a pixel).
  struct PairLooks {
    PanTilt ptu;
    Eigen::Vector2d sum{0, 0};
    int n = 0;
    double depth_m = 0;  // camera depth of the first look's triangulated spot
  };
  std::vector<PairLooks> looks;
  const auto same_pair = [&](PanTilt a, PanTilt b) {
    const double rp = res.pan_rad > 0 ? res.pan_rad : 1e-9;
    const double rt = res.tilt_rad > 0 ? res.tilt_rad : 1e-9;
    return std::abs(a.pan_rad - b.pan_rad) < 0.5 * rp &&
           std::abs(a.tilt_rad - b.tilt_rad) < 0.5 * rt;
  };
  const auto add_look = [&](PanTilt p, const Eigen::Vector2d& spot) -> std::size_t {
    std::size_t k = 0;
    while (k < looks.size() && !same_pair(looks[k].ptu, p)) ++k;
    if (k == looks.size()) {
      double depth = 0;
      if (const auto tri = geom::triangulate_spot(rig, cam.intrinsics, cam.pan_rad, cam.tilt_rad,
                                                  p.pan_rad, p.tilt_rad, spot))
        depth = (tri->point_in_ldv - ray_for(req.destination_px).origin).dot(axis);
      looks.push_back({p, {0, 0}, 0, depth});
    }
    looks[k].sum += spot;
    ++looks[k].n;
    return k;
  };
  const auto mean_spot = [&](std::size_t k) -> Eigen::Vector2d {
    return looks[k].sum / looks[k].n;
  };
  // Speckle: the laser spot's image is a handful of bright grains spread over the spot, so its
  // centroid sits a few tenths of a pixel (up to ~0.6 px on the faint 172 m building) off the
  // beam's true landing point - the same offset for every look while the beam stays on the same
  // patch of the surface, so looking again from the same count pair does not average it out.
  // A neighbouring count pair moves the beam by more than the spot's diameter and shows a new
  // grain pattern. The spot of pair k is therefore estimated from every pair looked at near the
  // destination on the same surface: each one's mean spot, moved by the displacement the model
  // predicts between that pair and pair k (a few counts: the calibration's error cancels, and
  // the displacement hardly depends on the assumed depth), averaged one vote per pair. A pair
  // whose moved spot lands more than 1.5 px from pair k's own is on another surface (a depth
  // edge) or too far for the local model and is left out.
  struct Fused {
    Eigen::Vector2d px{0, 0};
    int pairs = 0;
  };
  // Only for faint spots: a bright spot's centroid is within ~0.2 px of the truth, and moving a
  // look a few pixels on a slanted corridor wall with the fronto-parallel model cost more than
  // that (seed 1: a 22 m spot ended 1.5 px off).
  const auto fused = [&](std::size_t k) -> Fused {
    Fused f;
    const auto at_k = predict_spot_px(rig, cam, looks[k].ptu, looks[k].depth_m);
    if (!at_k || !(looks[k].depth_m > 0) ||
        cam.intrinsics.fx_px / looks[k].depth_m >= kFaintFocalPerRange)
      return {mean_spot(k), 1};
    for (std::size_t j = 0; j < looks.size(); ++j) {
      const auto at_j = predict_spot_px(rig, cam, looks[j].ptu, looks[k].depth_m);
      if (!at_j) continue;
      const Eigen::Vector2d moved = mean_spot(j) + (*at_k - *at_j);
      if (j != k &&
          ((moved - mean_spot(k)).norm() > 1.5 || (mean_spot(j) - req.destination_px).norm() > 4.0))
        continue;
      f.px += moved;
      ++f.pairs;
    }
    f.px /= f.pairs;
    return f;
  };
  const auto fused_error = [&](std::size_t k) { return (fused(k).px - req.destination_px).norm(); };
  const double reachable_px = 2.0 * opt.tolerance_px;
  // The best count pair is taken as converged only within the tolerance plus the detection's
  // scatter on a faint spot (half a pixel): a pair measured 1.8 px off for a 1 px tolerance is
  // a destination no count pair reaches (PTU quantisation on the 172 m building, seed 5), to be
  // reported as such rather than claimed.
  const double accept_best_px = opt.tolerance_px + 0.5;
  struct ErrorSample {
    double inv_range;   // 1 / aimed range
    double along_px;    // signed spot error along the epipolar line (+: beyond the aim point)
    double distance_m;  // triangulated, to tell which surface the spot was on
  };
  std::optional<ErrorSample> short_side, long_side, previous;
  // The found spot closest to the destination so far: its aimed range, error and distance.
  struct BestSpot {
    double range_m;
    double error_px;
    double distance_m;
  };
  std::optional<BestSpot> best_spot;
  // Aimed ranges whose spot the camera did not see, and the one of them near `r` (within 3 %):
  // aiming there again would most likely lose the spot again.
  std::vector<double> lost_ranges;
  const auto near_lost = [&](double r) -> std::optional<double> {
    for (const double l : lost_ranges)
      if (std::abs(r - l) < 0.03 * l) return l;
    return std::nullopt;
  };
  // Of those, the ones whose beam image stayed inside the frame all the way to the scene's far
  // end: the far side was watched and showed no spot, so the beam was blocked or its spot hidden
  // (not merely outside the frame). The first of them between the aimed range `from` and a
  // proposed `to` (or within 3 % of it), taken off the list: each one diverts the search once,
  // or aims would creep towards it (seed 5, corridor: a spot occluded at 30 m from an aim at
  // 8.1 m, and a 23 m destination approached from 4.6 m in ever smaller steps).
  std::vector<double> blocked_ranges;
  const auto take_blocked_between = [&](double from, double to) -> std::optional<double> {
    auto first = blocked_ranges.end();
    for (auto l = blocked_ranges.begin(); l != blocked_ranges.end(); ++l) {
      const bool between = (*l - from) * (to - *l) > 0 || std::abs(to - *l) < 0.03 * *l;
      if (between && std::abs(*l - from) > 0.003 * from &&
          (first == blocked_ranges.end() || std::abs(*l - from) < std::abs(*first - from)))
        first = l;
    }
    if (first == blocked_ranges.end()) return std::nullopt;
    const double l = *first;
    blocked_ranges.erase(first);
    return l;
  };
  // Two spots are taken to be on different surfaces when their distances differ by over a
  // quarter: on a grazing corridor wall, spots a few tens of pixels apart differ by up to ~25 %.
  const auto same_surface = [](double a_m, double b_m) {
    return std::abs(a_m - b_m) < 0.25 * std::min(a_m, b_m);
  };
  int last_side = 0;
  bool confirmed = false;       // the speckle check's neighbouring pair, once per destination
  int extra_moves = 0;          // PTU moves within one iteration (the faint-spot re-look)
  bool faint_relooked = false;  // at most once per destination
  auto done = [&](Status s, std::string note) {
    out.status = std::move(s);
    out.note = std::move(note);
    out.device_time_s = clock.now_s() - t_start;
    return out;
  };
  // When no count pair gets closer (PTU quantisation on a grazing wall, where one count moves the
  // spot by pixels, or a depth edge the beam reaches only short of the destination pixel): the
  // best count pair looked at, if its mean spot is within `accept_best_px`, is where the
  // pointing ends - the PTU goes back there, the outcome says "converged (best reachable count
  // pair)" with that pair's measured error. Otherwise the failure `fail` is reported.
  const auto finish_best = [&](Status fail, std::string why) {
    std::optional<std::size_t> best;
    for (std::size_t k = 0; k < looks.size(); ++k)
      if (!best || fused_error(k) < fused_error(*best)) best = k;
    if (!best || fused_error(*best) > accept_best_px) return done(std::move(fail), std::move(why));
    const std::size_t b = *best;
    if (!same_pair(looks[b].ptu, current)) {
      if (Status s = plant.move_ptu(looks[b].ptu, stop); !s.ok())
        return done(s, "move refused or failed");
      ++out.iterations;
      auto o = observe(plant, rig, cam, req, opt.spot_retries, stop);
      if (!o) return done(o.status(), "observation failed");
      current = o->ptu;
      record(out, *o, out.history.empty() ? 0.0 : out.history.back().aim_range_m,
             req.destination_px);
      if (o->spot && same_pair(o->ptu, looks[b].ptu)) add_look(o->ptu, *o->spot);
    }
    const Eigen::Vector2d m = fused(b).px;
    out.spot_px = m;
    out.final_error_px = (m - req.destination_px).norm();
    out.converged = out.final_error_px <= accept_best_px && same_pair(current, looks[b].ptu);
    if (!out.converged) return done(std::move(fail), std::move(why));
    return done({}, "converged (best reachable count pair, " + why + ")");
  };
  for (int it = 1; it <= opt.max_iterations; ++it) {
    if (stop.stop_requested()) return done({StatusCode::cancelled, "pointing cancelled"}, "stop");
    // PTU command for the aim pixel's camera ray at `range`; also the aim point and its depth.
    const auto aim_at = [&](const Eigen::Vector2d& px)
        -> std::optional<std::tuple<PanTilt, Eigen::Vector3d, double>> {
      const geom::Ray3 r = ray_for(px);
      const Eigen::Vector3d t = r.origin + range * r.direction;
      const auto inv = geom::point_beam_at(rig, t, current);
      if (!inv) return std::nullopt;
      const double depth = (t - r.origin).dot(axis);
      return std::tuple{best_quantised(rig, cam, inv->ptu, res, depth, px), t, depth};
    };
    auto aimed = aim_at(aim_px);
    if (!aimed)
      return done({StatusCode::out_of_range, "no PTU angles send the beam to that pixel"},
                  "inverse pointing failed");
    auto [cmd, target, z] = *aimed;
    if (const auto local = local_count_search(seen, req.destination_px, res, opt.tolerance_px))
      cmd = *local;
    if (!looks.empty() && out.spot_px && same_pair(cmd, current)) {
      // The same count pair again would show the same spot. Shift the aim pixel by the residual
      // (calibration error) once; if that still gives this pair, nothing closer is predicted.
      const Eigen::Vector2d shifted = aim_px + (req.destination_px - *out.spot_px);
      const auto again = aim_at(shifted);
      if (!again || same_pair(std::get<0>(*again), current))
        return finish_best(
            {StatusCode::timeout, "pointing cannot get closer than its best count pair"},
            "no closer count pair");
      aim_px = shifted;
      std::tie(cmd, target, z) = *again;
    }
    const geom::Ray3 aim_ray = ray_for(aim_px);
    plant.expect_spot_at_range(target.norm());
    if (Status s = plant.move_ptu(cmd, stop); !s.ok()) return done(s, "move refused or failed");
    out.iterations = it + extra_moves;
    auto obs = observe(plant, rig, cam, req, opt.spot_retries, stop);
    if (!obs) return done(obs.status(), "observation failed");
    current = obs->ptu;
    record(out, *obs, range, req.destination_px);
    if (!obs->spot || !obs->tri) {
      // The beam may have landed far from the aimed range with the LDV focused for that range:
      // a far spot (the lab's back wall at 172 m) defocused by a hundred steps spreads its
      // light over tens of pixels and vanishes in the camera noise. Before moving, refocus for
      // the scene's ranges, far to near, and look again at each (near spots are bright enough
      // to be found at almost any focus, so few looks are needed).
      for (const double r : refocus_ranges(req, target.norm())) {
        if (stop.stop_requested()) break;
        plant.expect_spot_at_range(r);
        auto again = observe(plant, rig, cam, req, 0, stop);
        if (!again) return done(again.status(), "observation failed");
        if (again->spot && again->tri) {
          obs = std::move(again);
          out.history.back().spot_px = obs->spot;
          out.history.back().distance_m = obs->tri->distance_m;
          out.history.back().error_px = (*obs->spot - req.destination_px).norm();
          out.spot_px = obs->spot;
          out.final_error_px = out.history.back().error_px;
          out.spot = obs->tri;
          break;
        }
      }
    }
    // Where the beam's image leaves the frame, from the aimed range towards `to` (in 1 / range;
    // empty when the whole image between them stays inside the frame).
    const auto exit_gap = [&](double to) -> std::optional<double> {
      const auto ray_now = geom::laser_ray(rig, current.pan_rad, current.tilt_rad);
      if (!ray_now) return std::nullopt;
      const geom::Rigid3 cam_from_ldv =
          geom::ldv_from_camera(rig, cam.pan_rad, cam.tilt_rad).inverse();
      for (int k = 1; k <= 48; ++k) {
        const double inv_r = 1.0 / range + (1.0 / to - 1.0 / range) * k / 48.0;
        const auto px = geom::project(
            cam.intrinsics,
            cam_from_ldv * (ray_now->virtual_source_in_ldv + ray_now->direction_in_ldv / inv_r));
        if (!px || !geom::in_image(cam.intrinsics, *px, 8.0)) return std::abs(inv_r - 1.0 / range);
      }
      return std::nullopt;
    };
    // The farthest range whose spot the camera would see from here: the far end of the scene,
    // or where the beam's image leaves the frame on the far side.
    const auto far_seen_m = [&] {
      const auto gap = exit_gap(hi);
      return gap && 1.0 / range - *gap > 1.0 / hi ? 1.0 / (1.0 / range - *gap) : hi;
    };
    if ((!obs->spot || !obs->tri) && !faint_relooked && res.pan_rad > 0 &&
        cam.intrinsics.fx_px / far_seen_m() < kFaintFocalPerRange) {
      // A far spot is faint: its light in the image falls as (f / range)^2, and at f / range
      // under 25 (the lab's 172 m building at f = 2500 px: a focused spot peaks near 20 grey
      // levels) whether the detector sees it depends on its speckle pattern, which stays the
      // same while the beam stays on the same spot of the surface and the focus is unchanged,
      // so looking again from here would mostly see the same. One PTU count to the side moves
      // the spot by about half a pixel and the beam by more than its diameter on the surface:
      // a new speckle pattern (and new camera noise). Once per destination, before the aim
      // is moved elsewhere (the aimed range may well be right).
      // Also when the aimed range is a bright one but the beam's image in the frame reaches the
      // faint ranges (seed 1: a 172 m destination aimed at the previous 22 m, the whole beam
      // in view, its faint spot missed at every refocus): then focused for the farthest.
      faint_relooked = true;
      const PanTilt side{current.pan_rad + res.pan_rad, current.tilt_rad};
      plant.expect_spot_at_range(cam.intrinsics.fx_px / target.norm() < kFaintFocalPerRange
                                     ? target.norm()
                                     : std::min(far_seen_m(), 0.8 * hi));
      if (Status s = plant.move_ptu(side, stop); !s.ok()) return done(s, "move refused or failed");
      out.iterations = it + ++extra_moves;
      auto again = observe(plant, rig, cam, req, opt.spot_retries, stop);
      if (!again) return done(again.status(), "observation failed");
      current = again->ptu;
      record(out, *again, range, req.destination_px);
      obs = std::move(again);
    }
    if (!obs->spot || !obs->tri) {
      // The beam landed where the camera cannot see it (occluded, off the image): try the other
      // half of the bracket.
      if (++lost > 5)
        return finish_best({StatusCode::device_error, "laser spot lost"},
                           "spot not found six times");
      lost_ranges.push_back(range);
      if (!exit_gap(hi)) blocked_ranges.push_back(range);
      if (best_spot) {
        // A spot was seen on the way here and this aim lost it: the beam was blocked before the
        // scene (the lab's near objects beside the camera's view block beams aimed past a 20 m
        // board at its edge, seed 3 and 5) or its spot is hidden behind a nearer surface. The
        // destination is then most likely between the two aims: half way (in 1 / range) back
        // towards the aim of the spot closest to the destination, unless that was lost before.
        const double back = inverse_middle(best_spot->range_m, range);
        if (!near_lost(back) && std::abs(back - best_spot->range_m) > 0.003 * back) {
          range = back;
          continue;
        }
      }
      // Where the beam leaves the image tells which side was not seen: the camera watched the
      // beam's whole image inside the frame, so a spot that is not there landed where the beam's
      // image is outside it. The side whose exit is nearer the aimed range (in 1 / range) is
      // tried first; the far side by aiming at the scene's far end (the lab's top rows: the
      // beam aimed short at the 172 m building lands beside the frame, never nearer). The near
      // side: the spot is nearer than where the beam's image leaves the frame, so the aim moves
      // past that exit by as much again in 1 / range (a step that keeps the new aim's beam
      // image overlapping the part already watched, instead of halving the bracket towards
      // the scene's near end: aimed at 4 m, the beam crosses the destination's ray there and
      // misses a 1 m board at 20 m by metres). When the whole beam images inside the frame
      // (occluded, not detected), the near bracket half.
      const auto far_gap = exit_gap(hi), near_gap = exit_gap(lo);
      // The beam's image spans about the same width in 1 / range whatever the aimed range (the
      // parallax is linear in 1 / range), so aimed at the far end it watches everything from
      // there back to the part seen now when the two gaps together span the unseen far side:
      // one look then settles the far side, which goes first (seed 5: a 172 m destination
      // aimed at the previous 18 m saw the beam leave the frame nearer on the near side, and
      // the near steps never found it).
      const bool far_in_one_look =
          far_gap && near_gap && *far_gap + *near_gap >= 1.0 / range - 1.0 / hi;
      if (far_gap && (!near_gap || *far_gap < *near_gap || far_in_one_look) && range < 0.99 * hi)
        range = hi;
      else if (near_gap && 1.0 / range + 2.0 * *near_gap < 1.0 / lo)
        range = 1.0 / (1.0 / range + 2.0 * *near_gap);
      else
        range =
            inverse_middle(lo, hi) == range ? inverse_middle(lo, range) : inverse_middle(lo, hi);
      continue;
    }
    seen.push_back({obs->ptu, *obs->spot, obs->tri->distance_m});
    const std::size_t here = add_look(obs->ptu, *obs->spot);
    // Ends the pointing on pair k when its fused spot is within the tolerance. When only pair
    // k's own grains are behind that estimate, the spot is faint (f / range under 25: the
    // grains are few and dim and the centroid scatters most; seed 5 and 1: up to 0.6 px off
    // the truth) and its estimate is more than half the tolerance off the destination, the
    // neighbouring count pair the model predicts closest to the destination is looked at first
    // (once per destination, one PTU move counted as an iteration). The pointing ends there if
    // its fused estimate (both pairs) is within the tolerance, else back on pair k if its own
    // is; otherwise it goes on. Bright spots are taken on one pair (their centroid is within
    // ~0.2 px of the truth; checking them too cost a median iteration on seed 5).
    const auto try_converge = [&](std::size_t k,
                                  const Observation& o) -> std::optional<PointingOutcome> {
      const Fused f = fused(k);
      const bool faint = cam.intrinsics.fx_px / o.tri->distance_m < kFaintFocalPerRange;
      if (f.pairs < 2 && !confirmed && res.pan_rad > 0 && res.tilt_rad > 0 && faint &&
          (f.px - req.destination_px).norm() > kConfirmFraction * opt.tolerance_px) {
        confirmed = true;
        const auto at_k = predict_spot_px(rig, cam, looks[k].ptu, looks[k].depth_m);
        std::optional<PanTilt> side;
        double side_e = 1e18;
        for (int dp = -1; dp <= 1; ++dp) {
          for (int dt = -1; dt <= 1; ++dt) {
            if (dp == 0 && dt == 0) continue;
            const PanTilt c{looks[k].ptu.pan_rad + dp * res.pan_rad,
                            looks[k].ptu.tilt_rad + dt * res.tilt_rad};
            const auto at_c = predict_spot_px(rig, cam, c, looks[k].depth_m);
            if (!at_k || !at_c) continue;
            const double e = (mean_spot(k) + (*at_c - *at_k) - req.destination_px).norm();
            if (e < side_e) side_e = e, side = c;
          }
        }
        if (side) {
          const auto look_at = [&](PanTilt c) -> Status {
            plant.expect_spot_at_range(o.tri->distance_m);
            if (Status s = plant.move_ptu(c, stop); !s.ok()) return s;
            out.iterations = it + ++extra_moves;
            auto seen_now = observe(plant, rig, cam, req, opt.spot_retries, stop);
            if (!seen_now) return seen_now.status();
            current = seen_now->ptu;
            record(out, *seen_now, range, req.destination_px);
            if (seen_now->spot && seen_now->tri && same_pair(seen_now->ptu, c)) {
              seen.push_back({seen_now->ptu, *seen_now->spot, seen_now->tri->distance_m});
              add_look(seen_now->ptu, *seen_now->spot);
            }
            return {};
          };
          if (Status s = look_at(*side); !s.ok()) return done(s, "move or look failed");
          // The pair the PTU is at now if its estimate is within the tolerance (no move back).
          std::size_t best = k;
          for (std::size_t j = 0; j < looks.size(); ++j)
            if (same_pair(looks[j].ptu, *side) && same_pair(looks[j].ptu, current) &&
                fused_error(j) <= opt.tolerance_px)
              best = j;
          if (fused_error(best) > opt.tolerance_px) return std::nullopt;
          if (!same_pair(current, looks[best].ptu)) {
            if (Status s = look_at(looks[best].ptu); !s.ok()) return done(s, "move or look failed");
            if (!same_pair(current, looks[best].ptu)) return std::nullopt;
          }
          k = best;
        }
      } else if ((f.px - req.destination_px).norm() > opt.tolerance_px) {
        return std::nullopt;
      }
      const Fused end = fused(k);
      if ((end.px - req.destination_px).norm() > opt.tolerance_px) return std::nullopt;
      out.converged = true;
      out.spot_px = end.px;
      out.final_error_px = (end.px - req.destination_px).norm();
      if (!out.history.empty()) {
        out.history.back().spot_px = end.px;
        out.history.back().error_px = out.final_error_px;
      }
      return done({}, end.pairs > 1 ? "converged (speckle-averaged over " +
                                          std::to_string(end.pairs) + " count pairs)"
                                    : "converged");
    };
    if (fused_error(here) <= opt.tolerance_px)
      if (auto end = try_converge(here, *obs)) return *end;
    if (req.accept_spot && req.accept_spot(*obs->spot, *obs->tri)) {
      out.accepted = true;
      return done({}, "accepted short of the destination");
    }
    // Just outside the tolerance: look again from here (no move) and average, up to three looks;
    // the detection's scatter, not the aim, may be what is left.
    while (looks[here].n < 3 && (mean_spot(here) - req.destination_px).norm() <= reachable_px) {
      auto again = observe(plant, rig, cam, req, 0, stop);
      if (!again) return done(again.status(), "observation failed");
      if (!again->spot || !same_pair(again->ptu, looks[here].ptu)) break;
      add_look(again->ptu, *again->spot);
    }
    if (looks[here].n > 1) {
      obs->spot = mean_spot(here);
      obs->tri = geom::triangulate_spot(rig, cam.intrinsics, cam.pan_rad, cam.tilt_rad,
                                        obs->ptu.pan_rad, obs->ptu.tilt_rad, *obs->spot);
      out.spot_px = obs->spot;
      out.final_error_px = (*obs->spot - req.destination_px).norm();
      out.history.back().spot_px = obs->spot;
      out.history.back().error_px = out.final_error_px;
      if (fused_error(here) <= opt.tolerance_px && same_pair(current, looks[here].ptu)) {
        out.spot = obs->tri;
        if (auto end = try_converge(here, *obs)) return *end;
      }
    }
    // Which side of the aim point did the beam land? Along the beam, farther hits image farther
    // along the epipolar line.
    const auto& ray_now = geom::laser_ray(rig, obs->ptu.pan_rad, obs->ptu.tilt_rad);
    double along = 0;
    if (ray_now) {
      const geom::Rigid3 cam_from_ldv =
          geom::ldv_from_camera(rig, cam.pan_rad, cam.tilt_rad).inverse();
      const double tl = obs->tri->t_laser_m;
      const auto a = geom::project(
          cam.intrinsics,
          cam_from_ldv * (ray_now->virtual_source_in_ldv + 0.97 * tl * ray_now->direction_in_ldv));
      const auto b = geom::project(
          cam.intrinsics,
          cam_from_ldv * (ray_now->virtual_source_in_ldv + 1.03 * tl * ray_now->direction_in_ldv));
      const auto pred = predict_spot_px(rig, cam, obs->ptu, z);
      if (a && b && pred && (*b - *a).norm() > 1e-9)
        along = (*obs->spot - *pred).dot((*b - *a).normalized());
    }
    const double inv_range = 1.0 / range;
    const double error_now = (*obs->spot - req.destination_px).norm();
    if (best_spot && error_now > 2.0 * best_spot->error_px &&
        !same_surface(obs->tri->distance_m, best_spot->distance_m)) {
      // The spot jumped to another surface and farther from the destination than the best spot:
      // the aim went past an edge near the destination (seed 1, lab: a 40 m destination beside
      // the 172 m building, aimed at 40.8 m from a spot 4 px off at 39.8 m). Its side of the
      // aim says nothing about the destination's surface, so it neither narrows the bracket nor
      // enters the secant; the next aim goes half way (in 1 / range) back towards the best
      // spot's.
      const double next = inverse_middle(best_spot->range_m, range);
      if (std::abs(next - range) < 1e-4 * range)
        return finish_best(
            {StatusCode::device_error, "cannot converge: the destination is on a depth edge"},
            "edge overshoot");
      range = next;
      continue;
    }
    if (!best_spot || error_now < best_spot->error_px)
      best_spot = BestSpot{range, error_now, obs->tri->distance_m};
    // Bracket the destination's range: a beam aimed short of the surface lands beyond the aim
    // point (along > 0), one aimed past it lands in front.
    if (along > 0) {
      if (range >= lo) {
        lo = range;
        lo_distance_m = obs->tri->distance_m;
      }
      short_side = {inv_range, along, obs->tri->distance_m};
    } else {
      if (range <= hi) {
        hi = range;
        hi_distance_m = obs->tri->distance_m;
      }
      long_side = {inv_range, along, obs->tri->distance_m};
    }
    // Next range. First from the surface the spot landed on, taken as fronto-parallel; once two
    // ranges have been tried, by the secant (or, when they bracket the destination, Illinois
    // false position) on the along-line error in 1/range, which is nearly linear for a plane and
    // so converges in a few steps on slanted walls where the fronto-parallel guess creeps.
    const double z_hit = (obs->tri->point_in_ldv - aim_ray.origin).dot(axis);
    double next = range_for_depth(aim_ray, axis, z_hit);
    const auto root = [](const ErrorSample& a, const ErrorSample& b) -> std::optional<double> {
      if (std::abs(a.along_px - b.along_px) < 1e-9) return std::nullopt;
      const double inv_root =
          a.inv_range - a.along_px * (b.inv_range - a.inv_range) / (b.along_px - a.along_px);
      if (!(inv_root > 0)) return std::nullopt;
      return 1.0 / inv_root;
    };
    // False position only between two ends whose spots were on the same surface as this one:
    // the along-line error is nearly linear in 1 / range on one surface, not across an edge
    // (seed 1, lab: between a 30 m and a 40 m surface it aimed past the 40 m one's edge). The
    // secant on the previous sample is kept whatever its surface: checking it too broke
    // pointing on grazing corridor walls, where consecutive spots far apart can differ by more
    // than a quarter in distance.
    const auto on_this_surface = [&](const std::optional<ErrorSample>& e) {
      return e && same_surface(e->distance_m, obs->tri->distance_m);
    };
    std::optional<double> refined;
    if (on_this_surface(short_side) && on_this_surface(long_side)) {
      // Illinois: when the same end moved twice in a row, halve the other end's error so false
      // position does not stall on a curved error.
      if (along > 0 ? last_side > 0 : last_side < 0)
        (along > 0 ? long_side : short_side)->along_px *= 0.5;
      refined = root(*short_side, *long_side);
    } else if (previous) {
      refined = root(*previous, {inv_range, along, obs->tri->distance_m});
    }
    last_side = along > 0 ? 1 : -1;
    previous = ErrorSample{inv_range, along, obs->tri->distance_m};
    // A bracket end set by a spot on another surface does not bound this surface's estimate
    // (seed 3, lab: a 20 m object in front of a 34 m wall set the far end at 32 m, and instead
    // of the wall's fronto-parallel guesses at 34-37 m the bracket was bisected, each aim only
    // halving the error, 205 px down to 8 px at the iteration cap).
    const auto other_surface = [&](const std::optional<double>& d) {
      return d && !same_surface(*d, obs->tri->distance_m);
    };
    const double lo_here = other_surface(lo_distance_m) ? req.near_m : lo;
    const double hi_here = other_surface(hi_distance_m) ? req.far_m : hi;
    if (refined && *refined > lo_here && *refined < hi_here) next = *refined;
    if (!(next > lo_here && next < hi_here)) next = inverse_middle(lo, hi);
    // Not where the spot was lost before, nor past an aim where the beam was blocked: half way
    // there instead. Seed 3, lab: aimed at 14 m beside a 20 m board, the beam passed it and
    // landed on the 172 m building, whose fronto-parallel guess went back to 172 m, where the
    // beam had been blocked at 10 m (outside the camera's view), or past 40 m, blocked as well.
    if (const auto l = near_lost(next))
      next = inverse_middle(range, *l);
    else if (const auto b = take_blocked_between(range, next))
      next = inverse_middle(range, *b);
    const bool consistent = std::abs(next - range) < 0.003 * range;
    if (consistent) {
      // The range is right; what is left is calibration error (or PTU quantisation): shift the
      // aim pixel by the residual.
      aim_px += req.destination_px - *obs->spot;
    }
    if ((hi - lo) < 1e-4 * range && !consistent)
      return finish_best(
          {StatusCode::device_error, "cannot converge: the destination is on a depth edge"},
          "bracket collapsed");
    range = next;
  }
  return finish_best({StatusCode::timeout, "pointing did not converge within the iteration limit"},
                     "iteration cap");
}

PointingOutcome point_paper(PointingPlant& plant, const geom::RigCalibration& calib, Clock& clock,
                            const PointingRequest& req, const PaperPointingOptions& opt,
                            std::stop_token stop) {
  PointingOutcome out;
  const double t_start = clock.now_s();
  const geom::RigExtrinsics& rig = calib.extrinsics;
  const CameraPose& cam = req.camera;
  const Eigen::Vector3d axis = camera_axis_in_ldv(rig, cam);
  auto done = [&](Status s, std::string note) {
    out.status = std::move(s);
    out.note = std::move(note);
    out.device_time_s = clock.now_s() - t_start;
    return out;
  };
  // P_i(0): the current spot, which has a distance.
  const double focus_range = req.range_guess_m.value_or(std::sqrt(req.near_m * req.far_m));
  plant.expect_spot_at_range(focus_range);
  auto obs = observe(plant, rig, cam, req, 1, stop);
  if (!obs) return done(obs.status(), "observation failed");
  if (!obs->spot || !obs->tri) {
    // No spot in view: the paper's first move, PTU angles at half the camera's angles to the
    // destination - with the calibrated rig, the beam parallel to the destination's camera ray
    // (aimed at its point at infinity).
    const geom::Ray3 ray =
        geom::camera_ray_in_ldv(rig, cam.intrinsics, cam.pan_rad, cam.tilt_rad, req.destination_px);
    const auto inv = geom::point_beam_at(rig, ray.origin + 1e4 * ray.direction, obs->ptu);
    if (!inv)
      return done({StatusCode::out_of_range, "no PTU angles for that pixel"}, "half angles");
    if (Status s = plant.move_ptu(inv->ptu, stop); !s.ok())
      return done(s, "move refused or failed");
    obs = observe(plant, rig, cam, req, 1, stop);
    if (!obs) return done(obs.status(), "observation failed");
  }
  record(out, *obs, 0.0, req.destination_px);
  if (!obs->spot || !obs->tri)
    return done({StatusCode::device_error, "no initial laser spot"}, "no P(0)");
  const PanTilt res = plant.ptu_resolution();
  for (int it = 1; it <= opt.max_iterations; ++it) {
    if (stop.stop_requested()) return done({StatusCode::cancelled, "pointing cancelled"}, "stop");
    const Eigen::Vector2d dp = req.destination_px - *obs->spot;
    if (dp.norm() < opt.tolerance_px) {
      out.converged = true;
      return done({}, "converged");
    }
    // Total PTU angles from the pixel displacement: the half-angle rule, written as the inverse
    // image Jacobian of the rig at the previous spot's depth (on the paper's rig, where the PTU
    // axes are parallel to the camera's, this is half the camera angles).
    const double z = (obs->tri->point_in_ldv - rig.camera_t_in_ldv_m).dot(axis);
    const double h = 1e-4;
    const auto p0 = predict_spot_px(rig, cam, obs->ptu, z);
    const auto pp = predict_spot_px(rig, cam, {obs->ptu.pan_rad + h, obs->ptu.tilt_rad}, z);
    const auto pt = predict_spot_px(rig, cam, {obs->ptu.pan_rad, obs->ptu.tilt_rad + h}, z);
    if (!p0 || !pp || !pt)
      return done({StatusCode::out_of_range, "beam does not project into the image"}, "jacobian");
    Eigen::Matrix2d j;
    j.col(0) = (*pp - *p0) / h;
    j.col(1) = (*pt - *p0) / h;
    if (std::abs(j.determinant()) < 1e-9)
      return done({StatusCode::out_of_range, "degenerate pointing geometry"}, "jacobian");
    Eigen::Vector2d step = j.inverse() * dp / opt.m;
    // A step smaller than one PTU count would never move: take at least one count.
    if (res.pan_rad > 0 && std::abs(step(0)) < res.pan_rad &&
        std::abs((j.inverse() * dp)(0)) > 0.5 * res.pan_rad)
      step(0) = std::copysign(res.pan_rad, step(0));
    if (res.tilt_rad > 0 && std::abs(step(1)) < res.tilt_rad &&
        std::abs((j.inverse() * dp)(1)) > 0.5 * res.tilt_rad)
      step(1) = std::copysign(res.tilt_rad, step(1));
    const PanTilt cmd{obs->ptu.pan_rad + step(0), obs->ptu.tilt_rad + step(1)};
    plant.expect_spot_at_range(obs->tri->distance_m);
    if (Status s = plant.move_ptu(cmd, stop); !s.ok()) return done(s, "move refused or failed");
    out.iterations = it;
    auto next = observe(plant, rig, cam, req, 1, stop);
    if (!next) return done(next.status(), "observation failed");
    record(out, *next, 0.0, req.destination_px);
    if (!next->spot || !next->tri)
      return done({StatusCode::device_error, "laser spot lost"}, "spot not on the segment");
    obs = std::move(next);
  }
  return done({StatusCode::timeout, "pointing did not converge within the iteration limit"},
              "iteration cap");
}

}  // namespace ldv::control
