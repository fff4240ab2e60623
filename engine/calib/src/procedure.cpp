// The calibration procedure with the devices (see procedure.h): the wizard's steps driven by
// device I/O and the operator's hand actions.
#include "ldv/calib/procedure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "ldv/geometry/pointing.h"

namespace ldv::calib {
namespace {

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

Status in_step(const char* step, const Status& s) {
  if (s.ok()) return s;
  return Status(s.code(), std::string(step) + ": " + s.message());
}

// The readback of the camera as a CameraAim (device angles, not the commanded ones).
Result<CameraAim> camera_now(DeviceSet& d) {
  const auto p = d.camera->position();
  if (!p) return p.status();
  return CameraAim{p->pan_rad, p->tilt_rad, p->zoom_position};
}

int widest_zoom(const geom::RigCalibration& cal) {
  return cal.intrinsics.entries().front().zoom_position;
}

}  // namespace

Status aim_camera(DeviceSet& d, const CameraAim& aim) {
  Status s = d.camera->move_to(aim.pan_rad, aim.tilt_rad);
  if (!s.ok()) return s;
  return d.camera->set_zoom(aim.zoom_position);
}

Status move_ptu(DeviceSet& d, double pan_rad, double tilt_rad) {
  Status s = d.ptu->move_to(pan_rad, tilt_rad);
  if (!s.ok()) return s;
  return d.ptu->await_motion(30.0);
}

Result<SpotMeasurement> measure_spot(DeviceSet& d, const vision::SpotSearchRegion& region,
                                     const vision::DifferenceSpotParams& params) {
  Status s = d.ldv->set_laser(false);
  if (!s.ok()) return s;
  auto off = d.camera->grab();
  s = d.ldv->set_laser(true);
  if (!s.ok()) return s;
  if (!off) return off.status();
  auto on = d.camera->grab();
  if (!on) return on.status();
  const auto det = vision::detect_spot_difference(on->image_bgr, off->image_bgr, region, params);
  if (!det) return Status(StatusCode::device_error, "no laser spot in the laser on/off difference");
  const auto cam = d.camera->position();
  if (!cam) return cam.status();
  const auto ptu = d.ptu->position();
  if (!ptu) return ptu.status();
  SpotMeasurement m;
  m.pixel = det->pixel;
  m.uncertainty_px = det->uncertainty_px;
  m.cam_pan_rad = cam->pan_rad;
  m.cam_tilt_rad = cam->tilt_rad;
  m.zoom_position = cam->zoom_position;
  m.ptu_pan_rad = ptu->pan_rad;
  m.ptu_tilt_rad = ptu->tilt_rad;
  return m;
}

Result<PointedSpot> point_at_click(DeviceSet& d, const geom::RigCalibration& cal,
                                   const TargetClick& click, double tolerance_px,
                                   const vision::DifferenceSpotParams& params,
                                   std::stop_token stop) {
  if (cal.intrinsics.empty()) return Status(StatusCode::invalid_argument, "no intrinsics");
  const geom::RigExtrinsics& rig = cal.extrinsics;
  const geom::Intrinsics k_click = cal.intrinsics.at(click.camera.zoom_position);
  const geom::Ray3 ray = geom::camera_ray_in_ldv(rig, k_click, click.camera.pan_rad,
                                                 click.camera.tilt_rad, click.pixel);
  // The click's ray in the camera frame, to find the same target at another zoom.
  const Eigen::Vector3d dir_cam =
      geom::ldv_from_camera(rig, click.camera.pan_rad, click.camera.tilt_rad).rotation.transpose() *
      ray.direction;
  double range_m = std::max(0.5, click.distance_guess_m);
  geom::PanTilt hint;
  if (auto p = d.ptu->position()) hint = *p;
  PointedSpot out;
  if (auto f = d.ldv->focus_step()) out.focus_step = *f;
  // Stage 0 at the widest zoom (large errors stay in view), stage 1 at the click's zoom.
  const int wide = widest_zoom(cal);
  const bool two_stage = wide != click.camera.zoom_position;
  for (int stage = two_stage ? 0 : 1; stage < 2; ++stage) {
    CameraAim aim = click.camera;
    if (stage == 0) aim.zoom_position = wide;
    Status s = aim_camera(d, aim);
    if (!s.ok()) return s;
    const geom::Intrinsics k = cal.intrinsics.at(aim.zoom_position);
    const auto target_px = geom::project(k, dir_cam);
    if (!target_px) return Status(StatusCode::invalid_argument, "click behind the camera");
    const double tol = stage == 0 ? 2.0 : tolerance_px;
    double search = stage == 0 ? 80.0 : 60.0;
    // First aim from the model at the guessed range; then closed loop on the image: the
    // correction is the model's angle difference between the click's point and the spot's
    // point at the spot's range, so a biased calibration still converges onto the click.
    std::optional<geom::PanTilt> cmd;
    for (int it = 0; it < 8; ++it) {
      if (stop.stop_requested()) return Status(StatusCode::cancelled, "pointing stopped");
      if (!cmd) {
        const auto beam = geom::point_beam_at(rig, ray.origin + range_m * ray.direction, hint);
        if (!beam) return Status(StatusCode::out_of_range, "the beam cannot reach the click");
        cmd = beam->ptu;
      }
      s = move_ptu(d, cmd->pan_rad, cmd->tilt_rad);
      if (!s.ok()) return s;
      hint = *cmd;
      vision::SpotSearchRegion region;
      region.seed = *target_px;
      region.seed_radius_px = search;
      auto m = measure_spot(d, region, params);
      if (!m) {
        if (search < 400.0) {  // widen once, then give up
          search *= 3.0;
          continue;
        }
        if (stage == 0) break;  // too faint at the wide zoom: try at the click's zoom
        return Status(StatusCode::device_error, "pointing: spot not found near the click");
      }
      const auto tri = geom::triangulate_spot(rig, k, m->cam_pan_rad, m->cam_tilt_rad,
                                              m->ptu_pan_rad, m->ptu_tilt_rad, m->pixel);
      if (!tri) return Status(StatusCode::device_error, "pointing: rays do not triangulate");
      out.spot = *m;
      out.triangulation = *tri;
      out.click_error_px = (m->pixel - *target_px).norm();
      ++out.iterations;
      range_m = std::max(0.5, tri->t_camera_m);
      // Refocus for the range found; the next spot is then small and its centre unbiased.
      if (s = focus_for(*d.ldv, cal.focus, tri->distance_m); !s.ok()) return s;
      const auto step_now = d.ldv->focus_step();
      if (!step_now) return step_now.status();
      search = std::max(20.0, std::min(search, 3.0 * out.click_error_px + 15.0));
      if (out.click_error_px < tol && std::abs(*step_now - out.focus_step) <= 3) break;
      out.focus_step = *step_now;
      const auto a_click = geom::point_beam_at(rig, ray.origin + range_m * ray.direction, hint);
      const auto a_spot = geom::point_beam_at(rig, tri->point_in_ldv, hint);
      if (!a_click || !a_spot) return Status(StatusCode::out_of_range, "pointing: no correction");
      cmd->pan_rad = m->ptu_pan_rad + a_click->ptu.pan_rad - a_spot->ptu.pan_rad;
      cmd->tilt_rad = m->ptu_tilt_rad + a_click->ptu.tilt_rad - a_spot->ptu.tilt_rad;
    }
    if (stage == 1 && out.iterations == 0) {
      return Status(StatusCode::device_error, "pointing: no spot");
    }
  }
  return out;
}

std::vector<cv::Point2f> board_hull(const std::vector<cv::Point2f>& corners, const BoardSpec& b) {
  const int c = b.inner_cols, r = b.inner_rows;
  return {corners[0], corners[c - 1], corners[r * c - 1], corners[(r - 1) * c]};
}

Status focus_for(Vibrometer& ldv, const geom::FocusLaw& law, double distance_m) {
  const double step = law.step_for_distance(distance_m);
  if (!std::isfinite(step)) return {};
  const int want = law.clamp_step(step);
  const auto now = ldv.focus_step();
  if (now && std::abs(*now - want) <= 3) return {};
  return ldv.set_focus_step(want);
}

Status focus_on_board(Vibrometer& ldv, const geom::RigCalibration& calibration,
                      const CameraAim& camera, const geom::Rigid3& camera_from_board,
                      const BoardSpec& board) {
  const geom::RigExtrinsics& rig = calibration.extrinsics;
  const geom::Rigid3 ldv_from_cam = geom::ldv_from_camera(rig, camera.pan_rad, camera.tilt_rad);
  const double span_x = board.square_m * (board.inner_cols - 1);
  const double span_y = board.square_m * (board.inner_rows - 1);
  const Eigen::Vector3d centre =
      ldv_from_cam * (camera_from_board * Eigen::Vector3d(0.5 * span_x, 0.5 * span_y, 0));
  const auto home = geom::laser_ray(rig, 0.0, 0.0);
  if (!home) return {};
  return focus_for(ldv, calibration.focus, (centre - home->virtual_source_in_ldv).norm());
}

std::vector<Eigen::Vector3d> dark_square_targets(const BoardSpec& board,
                                                 const geom::Rigid3& camera_from_board,
                                                 const geom::Intrinsics& k,
                                                 const cv::Mat& frame_bgr, std::size_t want) {
  cv::Mat grey;
  cv::cvtColor(frame_bgr, grey, cv::COLOR_BGR2GRAY);
  std::vector<Eigen::Vector3d> targets;
  for (int j = 0; j + 1 < board.inner_rows; ++j) {
    for (int i = 0; i + 1 < board.inner_cols; ++i) {
      const Eigen::Vector3d p_cam =
          camera_from_board *
          Eigen::Vector3d((i + 0.5) * board.square_m, (j + 0.5) * board.square_m, 0.0);
      const auto px = geom::project(k, p_cam);
      if (!px || !geom::in_image(k, *px, 2.0)) continue;
      const int x = static_cast<int>(std::lround(px->x()));
      const int y = static_cast<int>(std::lround(px->y()));
      if (grey.at<std::uint8_t>(y, x) < 110) targets.push_back(p_cam);
    }
  }
  if (targets.size() <= want) return targets;
  std::vector<Eigen::Vector3d> pick;  // spread over the dark squares
  for (std::size_t t = 0; t < want; ++t) pick.push_back(targets[t * targets.size() / want]);
  return pick;
}

ProcedureResult run_calibration(DeviceSet& d, CalibrationOperator& op, const ProcedureOptions& o,
                                std::stop_token stop) {
  ProcedureResult r;
  r.wizard = CalibrationWizard(o.wizard);
  CalibrationWizard& w = r.wizard;
  const double t0 = d.clock ? d.clock->now_s() : 0.0;
  auto finish = [&](Status s) -> ProcedureResult& {
    r.status = std::move(s);
    if (d.clock) r.device_time_s = d.clock->now_s() - t0;
    return r;
  };
  if (!d.camera || !d.ptu || !d.ldv) {
    return finish(Status(StatusCode::invalid_argument, "calibration needs camera, PTU and LDV"));
  }
  auto note = [&](const std::string& line) { r.log.push_back(line); };
  const BoardSpec& board = o.wizard.board;

  // ---- intrinsics --------------------------------------------------------------------------
  for (int zoom : o.wizard.zooms) {
    int got = 0;
    for (int v = 0; got < o.views_per_zoom && v < o.views_per_zoom + 3; ++v) {
      if (stop.stop_requested()) return finish(Status(StatusCode::cancelled, "stopped"));
      const auto aim = op.place_board_for_intrinsics(zoom, v, o.views_per_zoom);
      if (!aim) break;
      Status s = aim_camera(d, *aim);
      if (!s.ok()) return finish(in_step("intrinsics", s));
      auto frame = d.camera->grab();
      if (!frame) return finish(in_step("intrinsics", frame.status()));
      const BoardDetection det = detect_board(frame->image_bgr, board);
      if (!det.found) {
        ++r.intrinsics_views_missed;
        note(fmt("intrinsics: zoom %.0f view %.0f: board not found", zoom, v));
        continue;
      }
      s = w.add_board_view(zoom, det.corners_px);
      if (!s.ok()) return finish(in_step("intrinsics", s));
      ++got;
    }
  }
  op.remove_board();
  if (Status s = w.next(); !s.ok()) return finish(in_step("intrinsics", s));
  note(w.status().summary);
  {
    // Per-zoom results for the report: re-derive from the calibration table.
    for (const auto& e : w.calibration().intrinsics.entries()) {
      ZoomCalibration z;
      z.entry = e;
      r.zooms.push_back(z);
    }
  }
  std::vector<int> zooms;
  for (const auto& e : w.calibration().intrinsics.entries()) zooms.push_back(e.zoom_position);

  // ---- extrinsics --------------------------------------------------------------------------
  Eigen::Vector2d ptu_offset = Eigen::Vector2d::Zero();  // sum over the spots found
  int ptu_offset_n = 0;
  for (int b = 0; b < o.boards; ++b) {
    const auto aim = op.place_board_for_extrinsics(b, o.boards, zooms);
    if (!aim) break;
    Status s = aim_camera(d, *aim);
    if (!s.ok()) return finish(in_step("extrinsics", s));
    // The laser off while the board is captured, so the spot cannot disturb the corners.
    if (s = d.ldv->set_laser(false); !s.ok()) return finish(in_step("extrinsics", s));
    auto frame = d.camera->grab();
    if (!frame) return finish(in_step("extrinsics", frame.status()));
    if (s = d.ldv->set_laser(true); !s.ok()) return finish(in_step("extrinsics", s));
    const BoardDetection det = detect_board(frame->image_bgr, board);
    if (!det.found) {
      note(fmt("extrinsics: board %.0f not found", b));
      continue;
    }
    const auto cam = camera_now(d);
    if (!cam) return finish(in_step("extrinsics", cam.status()));
    const auto pose = w.set_board(det.corners_px, cam->zoom_position, cam->pan_rad, cam->tilt_rad);
    if (!pose) {
      note("extrinsics: " + pose.status().message());
      continue;
    }
    const std::vector<cv::Point2f> hull = board_hull(det.corners_px, board);
    const geom::RigExtrinsics& rig = w.calibration().extrinsics;  // the design until solved
    const geom::Rigid3 ldv_from_cam = geom::ldv_from_camera(rig, cam->pan_rad, cam->tilt_rad);
    s = focus_on_board(*d.ldv, w.calibration(), *cam, pose->camera_from_board, board);
    if (!s.ok()) return finish(in_step("extrinsics", s));
    const geom::Intrinsics k = w.calibration().intrinsics.at(cam->zoom_position);
    const std::vector<Eigen::Vector3d> targets =
        dark_square_targets(board, pose->camera_from_board, k, frame->image_bgr,
                            static_cast<std::size_t>(o.spots_per_side * o.spots_per_side));
    geom::PanTilt hint;
    for (const Eigen::Vector3d& p_cam : targets) {
      if (stop.stop_requested()) return finish(Status(StatusCode::cancelled, "stopped"));
      const auto beam = geom::point_beam_at(rig, ldv_from_cam * p_cam, hint);
      ++r.spots_tried;
      if (!beam) {
        ++r.spots_missed;
        continue;
      }
      hint = beam->ptu;
      // The design rig misses by a few mrad; the offset learnt from the spots found so far
      // (actual PTU angles minus the design's angles for where the spot landed) corrects it.
      const double pan = beam->ptu.pan_rad + (ptu_offset_n ? ptu_offset.x() / ptu_offset_n : 0.0);
      const double tilt = beam->ptu.tilt_rad + (ptu_offset_n ? ptu_offset.y() / ptu_offset_n : 0.0);
      if (s = move_ptu(d, pan, tilt); !s.ok()) {
        ++r.spots_missed;  // outside the PTU's limits: skip this spot
        continue;
      }
      vision::SpotSearchRegion region;
      const auto ptu = d.ptu->position();
      if (!ptu) return finish(in_step("extrinsics", ptu.status()));
      const auto predicted =
          ptu_offset_n ? geom::project(k, p_cam) : w.predicted_spot_px(ptu->pan_rad, ptu->tilt_rad);
      if (predicted) {
        region.seed = *predicted;
        region.seed_radius_px = o.spot_search_radius_px;
      }
      const auto m = measure_spot(d, region, o.spot);
      if (!m) {
        ++r.spots_missed;
        continue;
      }
      const cv::Point2f px(static_cast<float>(m->pixel.x()), static_cast<float>(m->pixel.y()));
      if (cv::pointPolygonTest(hull, px, false) <= 0) {
        ++r.spots_off_board;  // on the wall behind, or the board's edge: not on the plane
        continue;
      }
      s = w.add_spot(m->ptu_pan_rad, m->ptu_tilt_rad, m->pixel);
      if (!s.ok()) return finish(in_step("extrinsics", s));
      if (const auto landed = spot_point_in_camera(w.spots().back())) {
        if (const auto back = geom::point_beam_at(rig, ldv_from_cam * *landed, hint)) {
          ptu_offset += Eigen::Vector2d(m->ptu_pan_rad - back->ptu.pan_rad,
                                        m->ptu_tilt_rad - back->ptu.tilt_rad);
          ++ptu_offset_n;
        }
      }
    }
    note(fmt("extrinsics: board %.0f: %.0f spots so far", b, double(w.spots().size())));
  }
  op.remove_board();
  if (Status s = w.next(); !s.ok()) return finish(in_step("extrinsics", s));
  note(w.status().summary);

  // ---- focus curve -------------------------------------------------------------------------
  for (int t = 0; t < o.focus_targets; ++t) {
    if (stop.stop_requested()) return finish(Status(StatusCode::cancelled, "stopped"));
    const auto click = op.focus_target(t, o.focus_targets, zooms);
    if (!click) break;
    // On the tape is enough (the PTU count moves a far spot by several pixels at this zoom).
    const auto p = point_at_click(d, w.calibration(), *click, 6.0, o.spot, stop);
    if (!p) {
      note("focus curve: target " + std::to_string(t) + ": " + p.status().message());
      continue;
    }
    Status s = d.ldv->start_autofocus(AutofocusSpan::full);
    if (!s.ok()) return finish(in_step("focus curve", s));
    AutofocusState state = AutofocusState::searching;
    for (int poll = 0; poll < 400 && state == AutofocusState::searching; ++poll) {
      d.clock->sleep_for(0.1, stop);
      const auto st = d.ldv->autofocus_status();
      if (!st) return finish(in_step("focus curve", st.status()));
      state = st->state;
    }
    if (state != AutofocusState::found) {
      note("focus curve: target " + std::to_string(t) + ": autofocus did not find a peak");
      continue;
    }
    const auto step = d.ldv->focus_step();
    if (!step) return finish(in_step("focus curve", step.status()));
    const double dist = p->triangulation.distance_m;
    s = w.add_focus_sample(dist, *step);
    if (!s.ok()) {
      note("focus curve: " + s.message());
      continue;
    }
    r.focus_points.push_back(*p);
    r.focus_samples.push_back({dist, double(*step)});
    note(fmt("focus curve: %.2f m -> step %.0f (spot %.2f px from the click)", dist, *step,
             p->click_error_px));
  }
  if (Status s = w.next(); !s.ok()) return finish(in_step("focus curve", s));
  note(w.status().summary);

  // ---- validation --------------------------------------------------------------------------
  for (const TargetClick& click : op.plane_clicks(zooms)) {
    if (stop.stop_requested()) return finish(Status(StatusCode::cancelled, "stopped"));
    // The plane experiment needs points on the wall, not exactly at the clicks: 4 px will do.
    const auto p = point_at_click(d, w.calibration(), click, 4.0, o.spot, stop);
    if (!p) {
      note("validation: " + p.status().message());
      continue;
    }
    if (Status s = w.add_plane_point(p->triangulation.point_in_ldv); !s.ok()) {
      return finish(in_step("validation", s));
    }
    r.plane_points.push_back(*p);
  }
  if (Status s = w.next(); !s.ok()) return finish(in_step("validation", s));
  note(w.status().summary);
  return finish({});
}

}  // namespace ldv::calib
