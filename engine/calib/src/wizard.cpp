#include "ldv/calib/wizard.h"

#include <algorithm>
#include <cstdio>

namespace ldv::calib {
namespace {

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

}  // namespace

const char* to_string(WizardStep step) {
  switch (step) {
    case WizardStep::intrinsics: return "intrinsics";
    case WizardStep::extrinsics: return "extrinsics";
    case WizardStep::focus_curve: return "focus curve";
    case WizardStep::validation: return "validation";
    case WizardStep::save: return "save";
    case WizardStep::done: return "done";
  }
  return "?";
}

CalibrationWizard::CalibrationWizard(WizardConfig config) : config_(std::move(config)) {
  calibration_.extrinsics = config_.prior.design;
  calibration_.spot_pixel_error_px = config_.joint.spot_sigma_px;
  calibration_.ptu_resolution_rad = config_.ptu_resolution_rad;
  calibration_.source = "wizard";
}

Status CalibrationWizard::fail(Status s) {
  last_error_ = s.message();
  return s;
}

Status CalibrationWizard::wrong_step(const char* what) const {
  return Status(StatusCode::invalid_argument,
                std::string(what) + " is not part of the " + to_string(step_) + " step");
}

int CalibrationWizard::views_at(int zoom) const {
  return static_cast<int>(std::count_if(views_.begin(), views_.end(),
                                        [zoom](const auto& v) { return v.first == zoom; }));
}

WizardStatus CalibrationWizard::status() const {
  WizardStatus s;
  s.step = step_;
  s.step_name = to_string(step_);
  s.residuals = residuals_;
  s.last_error = last_error_;
  s.summary = summary_;
  switch (step_) {
    case WizardStep::intrinsics: {
      int have = 0;
      const int need = config_.min_views_per_zoom * static_cast<int>(config_.zooms.size());
      for (int z : config_.zooms) have += std::min(views_at(z), config_.min_views_per_zoom);
      s.progress = need > 0 ? double(have) / need : 0.0;
      s.instruction = "All zooms have enough board views: press Next to calibrate the intrinsics.";
      for (size_t i = 0; i < config_.zooms.size(); ++i) {
        const int v = views_at(config_.zooms[i]);
        if (v < config_.min_views_per_zoom) {
          s.instruction = "Zoom " + std::to_string(config_.zooms[i]) + " (" +
                          std::to_string(i + 1) + " of " + std::to_string(config_.zooms.size()) +
                          "): show the checkerboard filling about half the image, at a new tilt, "
                          "and capture (" +
                          std::to_string(v) + " of " + std::to_string(config_.min_views_per_zoom) +
                          " views).";
          break;
        }
      }
      break;
    }
    case WizardStep::extrinsics: {
      const double pb = std::min(1.0, double(boards_) / std::max(1, config_.min_boards));
      const double ps = std::min(1.0, double(spots_.size()) / std::max(1, config_.min_spots));
      s.progress = 0.5 * (pb + ps);
      if (boards_ < config_.min_boards || static_cast<int>(spots_.size()) < config_.min_spots) {
        s.instruction =
            "Place the board 3-8 m away at a new position and angle, capture it, then "
            "sweep the laser over it (click the spot if it is not found): " +
            std::to_string(boards_) + " of " + std::to_string(config_.min_boards) + " boards, " +
            std::to_string(spots_.size()) + " of " + std::to_string(config_.min_spots) + " spots.";
      } else {
        s.instruction =
            "Enough spots: press Next to solve the extrinsics (more board positions "
            "and wider PTU angles make it better).";
      }
      break;
    }
    case WizardStep::focus_curve: {
      const int n = static_cast<int>(focus_samples_.size());
      s.progress = std::min(1.0, double(n) / std::max(1, config_.min_focus_samples));
      s.instruction =
          n < config_.min_focus_samples
              ? "Aim the laser at a retro-reflective target at a new distance (5-140 m), let the "
                "device autofocus, and capture: " +
                    std::to_string(n) + " of " + std::to_string(config_.min_focus_samples) +
                    " distances."
              : "Enough distances: press Next to fit the focus curve (eq. 13).";
      break;
    }
    case WizardStep::validation: {
      const int n = static_cast<int>(plane_points_.size());
      s.progress = std::min(1.0, double(n) / std::max(1, config_.min_plane_points));
      s.instruction = n < config_.min_plane_points
                          ? "Aim at a flat wall or whiteboard (about 6 m) and sweep a grid of "
                            "laser points over it: " +
                                std::to_string(n) + " of " +
                                std::to_string(config_.min_plane_points) + " points."
                          : "Enough points: press Next for the plane fit.";
      break;
    }
    case WizardStep::save:
      s.progress = 0.0;
      s.instruction = "Press Save to write the calibration file.";
      break;
    case WizardStep::done:
      s.progress = 1.0;
      s.instruction = "Calibration saved.";
      break;
  }
  return s;
}

Status CalibrationWizard::add_board_view(int zoom, const std::vector<cv::Point2f>& corners) {
  if (step_ != WizardStep::intrinsics) return fail(wrong_step("a board view for intrinsics"));
  if (std::find(config_.zooms.begin(), config_.zooms.end(), zoom) == config_.zooms.end()) {
    return fail(Status(StatusCode::invalid_argument,
                       "zoom " + std::to_string(zoom) + " is not one of the wizard's zooms"));
  }
  const size_t want = static_cast<size_t>(config_.board.inner_cols * config_.board.inner_rows);
  if (corners.size() != want) {
    return fail(
        Status(StatusCode::invalid_argument, "board view has " + std::to_string(corners.size()) +
                                                 " corners, expected " + std::to_string(want)));
  }
  views_.emplace_back(zoom, corners);
  last_error_.clear();
  return {};
}

Result<BoardPose> CalibrationWizard::set_board(const std::vector<cv::Point2f>& corners, int zoom,
                                               double cam_pan, double cam_tilt) {
  if (step_ != WizardStep::extrinsics) return fail(wrong_step("a board placement"));
  if (calibration_.intrinsics.empty()) {
    return fail(Status(StatusCode::invalid_argument, "no intrinsics yet"));
  }
  const geom::Intrinsics k = calibration_.intrinsics.at(zoom);
  const auto pose = estimate_board_pose(corners, config_.board, k);
  if (!pose) {
    return fail(Status(StatusCode::invalid_argument, "board pose: solvePnP failed (corners: " +
                                                         std::to_string(corners.size()) + ")"));
  }
  SpotObservation b;
  b.board_id = boards_++;
  b.cam_pan_rad = cam_pan;
  b.cam_tilt_rad = cam_tilt;
  b.zoom_position = zoom;
  b.intrinsics = k;
  b.board = pose->plane;
  board_ = b;
  BoardObservation bo;
  bo.board_id = b.board_id;
  bo.cam_pan_rad = cam_pan;
  bo.cam_tilt_rad = cam_tilt;
  bo.zoom_position = zoom;
  bo.intrinsics = k;
  const std::vector<cv::Point3f> obj = config_.board.object_points();
  for (size_t i = 0; i < corners.size() && i < obj.size(); ++i) {
    bo.corners_px.emplace_back(corners[i].x, corners[i].y);
    bo.corners_in_board_m.emplace_back(obj[i].x, obj[i].y, obj[i].z);
  }
  bo.camera_from_board = pose->camera_from_board;
  bo.reprojection_rms_px = pose->reprojection_rms_px;
  board_views_.push_back(bo);
  last_error_.clear();
  return *pose;
}

std::optional<Eigen::Vector2d> CalibrationWizard::predicted_spot_px(double pan, double tilt) const {
  if (!board_) return std::nullopt;
  SpotObservation o = *board_;
  o.ptu_pan_rad = pan;
  o.ptu_tilt_rad = tilt;
  const geom::RigExtrinsics& rig = calibration_.extrinsics;
  const auto ray = geom::laser_ray(rig, pan, tilt);
  if (!ray) return std::nullopt;
  const geom::Rigid3 cam_from_ldv =
      geom::ldv_from_camera(rig, o.cam_pan_rad, o.cam_tilt_rad).inverse();
  const Eigen::Vector3d origin = cam_from_ldv * ray->virtual_source_in_ldv;
  const Eigen::Vector3d dir = cam_from_ldv.rotation * ray->direction_in_ldv;
  const double den = o.board.normal_in_camera.dot(dir);
  if (std::abs(den) < 1e-12) return std::nullopt;
  const double t = (o.board.offset_m - o.board.normal_in_camera.dot(origin)) / den;
  return geom::project(o.intrinsics, origin + t * dir);
}

Status CalibrationWizard::add_spot(double pan, double tilt, const Eigen::Vector2d& px) {
  if (!board_) {
    return fail(Status(StatusCode::invalid_argument, "capture a board before adding spots"));
  }
  SpotObservation o = *board_;
  o.ptu_pan_rad = pan;
  o.ptu_tilt_rad = tilt;
  o.spot_px = px;
  return add_spot_observation(o);
}

Status CalibrationWizard::add_spot_observation(const SpotObservation& obs) {
  if (step_ != WizardStep::extrinsics) return fail(wrong_step("a laser spot on the board"));
  if (!obs.spot_px.allFinite() || !spot_point_in_camera(obs)) {
    return fail(Status(StatusCode::invalid_argument,
                       "spot does not meet the board plane (pixel " +
                           fmt("%.1f, %.1f", obs.spot_px.x(), obs.spot_px.y()) + ")"));
  }
  if (!board_ || obs.board_id != board_->board_id) boards_ = std::max(boards_, obs.board_id + 1);
  spots_.push_back(obs);
  last_error_.clear();
  return {};
}

void CalibrationWizard::pick(double x, double y) {
  seed_ = Eigen::Vector2d(x, y);
}

std::optional<Eigen::Vector2d> CalibrationWizard::take_seed() {
  auto s = seed_;
  seed_.reset();
  return s;
}

Status CalibrationWizard::add_focus_sample(double distance_m, double best_step) {
  if (step_ != WizardStep::focus_curve) return fail(wrong_step("a focus sample"));
  if (!(distance_m > config_.prior.lens_to_mirror_m) || !std::isfinite(best_step)) {
    return fail(Status(
        StatusCode::invalid_argument,
        "focus sample " + fmt("%.3f m, step %.0f", distance_m, best_step) + " is not usable"));
  }
  focus_samples_.push_back({distance_m, best_step});
  last_error_.clear();
  return {};
}

Status CalibrationWizard::add_plane_point(const Eigen::Vector3d& p) {
  if (step_ != WizardStep::validation) return fail(wrong_step("a plane point"));
  if (!p.allFinite()) return fail(Status(StatusCode::invalid_argument, "non-finite plane point"));
  plane_points_.push_back(p);
  last_error_.clear();
  return {};
}

Status CalibrationWizard::next() {
  residuals_.clear();
  switch (step_) {
    case WizardStep::intrinsics: {
      if (config_.zooms.empty()) {
        return fail(Status(StatusCode::invalid_argument, "no zoom positions configured"));
      }
      std::vector<geom::ZoomIntrinsics> entries;
      zoom_results_.clear();
      // Widest first: zooms more than twice its focal length take its principal point (a PTZ
      // zoom lens keeps it nearly fixed; narrow views cannot locate it).
      std::vector<int> zooms = config_.zooms;
      std::sort(zooms.begin(), zooms.end());
      std::optional<geom::Intrinsics> widest;
      std::vector<std::vector<std::vector<cv::Point2f>>> views_of(zooms.size());
      std::vector<ZoomCalibration> locating;  // free principal point, within 2x the widest's f
      for (std::size_t i = 0; i < zooms.size(); ++i) {
        for (const auto& [zoom, corners] : views_)
          if (zoom == zooms[i]) views_of[i].push_back(corners);
        ZoomCalibration zc =
            calibrate_zoom(zooms[i], views_of[i], config_.board, config_.image_size);
        if (zc.ok() && widest && zc.entry.intrinsics.fx_px > 2.0 * widest->fx_px) {
          zc = calibrate_zoom(zooms[i], views_of[i], config_.board, config_.image_size, &*widest);
        } else if (zc.ok()) {
          locating.push_back(zc);
        }
        if (zc.ok() && !widest) widest = zc.entry.intrinsics;
        if (!zc.ok()) return fail(Status(StatusCode::invalid_argument, zc.error));
        zoom_results_.push_back(zc);
      }
      if (config_.shared_principal_point && widest) {
        if (const auto pp = shared_principal_point(locating)) {
          geom::Intrinsics held = *widest;
          held.cx_px = pp->x();
          held.cy_px = pp->y();
          for (std::size_t i = 0; i < zooms.size(); ++i) {
            ZoomCalibration zc =
                calibrate_zoom(zooms[i], views_of[i], config_.board, config_.image_size, &held);
            if (!zc.ok()) return fail(Status(StatusCode::invalid_argument, zc.error));
            zoom_results_[i] = zc;
          }
        }
      }
      for (const ZoomCalibration& zc : zoom_results_) {
        residuals_.push_back(zc.entry.reprojection_rms_px);
        entries.push_back(zc.entry);
      }
      calibration_.intrinsics = geom::ZoomIntrinsicsTable(entries);
      summary_ = "intrinsics at " + std::to_string(entries.size()) + " zooms, worst rms " +
                 fmt("%.3f px", *std::max_element(residuals_.begin(), residuals_.end()));
      step_ = WizardStep::extrinsics;
      break;
    }
    case WizardStep::extrinsics: {
      if (boards_ < config_.min_boards || static_cast<int>(spots_.size()) < config_.min_spots) {
        return fail(Status(StatusCode::invalid_argument,
                           "extrinsics need " + std::to_string(config_.min_boards) +
                               " boards and " + std::to_string(config_.min_spots) +
                               " spots, have " + std::to_string(boards_) + " and " +
                               std::to_string(spots_.size())));
      }
      baseline_ = four_step_baseline(spots_, config_.prior);
      if (!baseline_->ok()) return fail(Status(StatusCode::invalid_argument, baseline_->error));
      joint_ = solve_joint(spots_, config_.prior, baseline_->rig, config_.joint, board_views_);
      if (!joint_->ok()) return fail(Status(StatusCode::invalid_argument, joint_->error));
      calibration_.extrinsics = joint_->rig;
      residuals_ = joint_->residuals.per_observation_px;
      summary_ = "extrinsics: joint rms " + fmt("%.3f px", joint_->residuals.rms_px) +
                 " (four-step baseline " + fmt("%.3f px", baseline_->residuals.rms_px) + ")";
      step_ = WizardStep::focus_curve;
      break;
    }
    case WizardStep::focus_curve: {
      if (static_cast<int>(focus_samples_.size()) < config_.min_focus_samples) {
        return fail(Status(StatusCode::invalid_argument,
                           "the focus curve needs " + std::to_string(config_.min_focus_samples) +
                               " distances, have " + std::to_string(focus_samples_.size())));
      }
      focus_ = fit_focus_law(focus_samples_, calibration_.focus);
      if (!focus_->ok()) return fail(Status(StatusCode::invalid_argument, focus_->error));
      calibration_.focus = focus_->law;
      residuals_ = focus_->residuals_steps;
      summary_ = "focus curve: a " + fmt("%.4e", focus_->law.a) + ", b " +
                 fmt("%.4f", focus_->law.b) + ", max residual " +
                 fmt("%.1f steps", focus_->max_abs_steps);
      step_ = WizardStep::validation;
      break;
    }
    case WizardStep::validation: {
      if (static_cast<int>(plane_points_.size()) < config_.min_plane_points) {
        return fail(Status(StatusCode::invalid_argument,
                           "validation needs " + std::to_string(config_.min_plane_points) +
                               " plane points, have " + std::to_string(plane_points_.size())));
      }
      plane_ = fit_plane(plane_points_);
      if (!plane_->ok) {
        return fail(Status(StatusCode::invalid_argument, "plane points are collinear"));
      }
      for (double e : plane_->signed_errors_m) residuals_.push_back(1e3 * e);
      summary_ = "plane fit: mean distance " + fmt("%.2f mm", 1e3 * plane_->mean_abs_error_m) +
                 " over " + std::to_string(plane_points_.size()) + " points";
      step_ = WizardStep::save;
      break;
    }
    case WizardStep::save:
      return fail(Status(StatusCode::invalid_argument, "press Save (with a path) to finish"));
    case WizardStep::done:
      return fail(Status(StatusCode::invalid_argument, "the wizard has finished"));
  }
  last_error_.clear();
  return {};
}

Status CalibrationWizard::back() {
  switch (step_) {
    case WizardStep::intrinsics:
      return fail(Status(StatusCode::invalid_argument, "already at the first step"));
    case WizardStep::extrinsics: step_ = WizardStep::intrinsics; break;
    case WizardStep::focus_curve: step_ = WizardStep::extrinsics; break;
    case WizardStep::validation: step_ = WizardStep::focus_curve; break;
    case WizardStep::save: step_ = WizardStep::validation; break;
    case WizardStep::done: step_ = WizardStep::save; break;
  }
  last_error_.clear();
  return {};
}

Status CalibrationWizard::save(const std::string& path, const CalibrationMetadata& meta) {
  if (step_ != WizardStep::save && step_ != WizardStep::done) {
    return fail(Status(StatusCode::invalid_argument,
                       std::string("cannot save during the ") + to_string(step_) + " step"));
  }
  CalibrationMetadata m = meta;
  if (m.notes.empty()) m.notes = summary_;
  Status s = save_calibration(path, calibration_, m);
  if (!s.ok()) return fail(s);
  step_ = WizardStep::done;
  last_error_.clear();
  return {};
}

}  // namespace ldv::calib
