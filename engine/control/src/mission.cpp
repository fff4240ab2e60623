#include "ldv/control/mission.h"

#include <algorithm>
#include <cmath>

#include "ldv/control/device_guard.h"
#include "ldv/control/empty_view.h"
#include "ldv/control/focus.h"
#include "ldv/control/interlock.h"
#include "ldv/control/person_view.h"
#include "ldv/geometry/triangulation.h"

#if __has_include("ldv/vision/targets.h")
#include "ldv/vision/heads.h"
#include "ldv/vision/person_extent.h"
#include "ldv/vision/segmentation.h"
#include "ldv/vision/surfaces.h"
#include "ldv/vision/targets.h"
#define LDV_MISSION_HAS_VISION 1
#endif

namespace ldv::control {

void use_zoomed_watch(MissionOptions& options) {
  options.watch_beam_from_m = 0.0;
  options.watch.head_fraction = 0.0;
}

double MissionReport::detection_to_listening_s() const {
  if (selections.empty() || first_detection_s < 0 || selections.front().listening_s < 0) return -1;
  return selections.front().listening_s - first_detection_s;
}

#ifdef LDV_MISSION_HAS_VISION
namespace {

// The person the mission follows: the largest confirmed track (the nearest, in a corridor).
const vision::Track* largest_confirmed(const std::vector<vision::Track>& tracks) {
  const vision::Track* best = nullptr;
  for (const auto& t : tracks)
    if (t.confirmed && (!best || t.box.area() > best->box.area())) best = &t;
  return best;
}

// A candidate whose spot the camera cannot find (a dark surface, a beam landing out of view) would
// hold the mission for as long as the pointing keeps looking: up to five searches of 2.4 s
// (ldv-bench safety, seed 19: 11 s on one candidate). Once the searches that found nothing have
// taken the candidate's budget, every further one fails at once as cancelled and the pointing
// gives the candidate up. Searches that find the spot do not count: the paper's incremental
// pointing needs ten of them and more (a budget on all its time failed every candidate of it).
class BudgetedPlant final : public PointingPlant {
 public:
  BudgetedPlant(PointingPlant& inner, const Clock& clock, double budget_s)
      : inner_(inner), clock_(clock), budget_s_(budget_s) {}
  Status move_ptu(geom::PanTilt target, std::stop_token stop) override {
    return inner_.move_ptu(target, stop);
  }
  Result<geom::PanTilt> ptu_position() override { return inner_.ptu_position(); }
  geom::PanTilt ptu_resolution() const override { return inner_.ptu_resolution(); }
  Result<Eigen::Vector2d> find_spot(const geom::EpipolarSegment& search,
                                    std::stop_token stop) override {
    if (fruitless_s_ >= budget_s_)
      return Status(StatusCode::cancelled, "the candidate's spot-search budget is spent");
    const double t0 = clock_.now_s();
    auto spot = inner_.find_spot(search, stop);
    if (!spot) fruitless_s_ += clock_.now_s() - t0;
    return spot;
  }
  void expect_spot_at_range(double range_m) override { inner_.expect_spot_at_range(range_m); }

 private:
  PointingPlant& inner_;
  const Clock& clock_;
  double budget_s_;
  double fruitless_s_ = 0;
};

// While listening, the followed person is the confirmed track that overlaps where they were most
// (else the nearest to it), not the largest: a crosser walking past near the rig is larger
// (ldv-bench safety, seed 23: the mission re-selected around a crosser 4 m from the rig, taken
// for the followed person walking away).
const vision::Track* followed_track(const std::vector<vision::Track>& tracks,
                                    const cv::Rect& last) {
  const vision::Track* best = nullptr;
  double best_iou = 0, best_d = 0;
  const cv::Point2d c0(last.x + 0.5 * last.width, last.y + 0.5 * last.height);
  for (const auto& t : tracks) {
    if (!t.confirmed) continue;
    const double iou = vision::box_iou(t.box, last);
    const double d =
        cv::norm(cv::Point2d(t.box.x + 0.5 * t.box.width, t.box.y + 0.5 * t.box.height) - c0);
    if (!best || iou > best_iou || (iou == best_iou && d < best_d))
      best = &t, best_iou = iou, best_d = d;
  }
  return best;
}

// The other people confirmed beside `followed` (crossers), in the view `camera`.
std::vector<PersonView> others_than(const std::vector<vision::Track>& tracks,
                                    const vision::Track* followed, const CameraPose& camera) {
  std::vector<PersonView> out;
  for (const auto& t : tracks)
    if (t.confirmed && &t != followed) out.push_back(person_view(t.box, camera));
  return out;
}

std::vector<Track> to_tracks(const std::vector<vision::Track>& tracks) {
  std::vector<Track> out;
  for (const auto& t : tracks)
    if (t.confirmed)
      out.push_back(
          {t.id, {double(t.box.x), double(t.box.y)}, {double(t.box.br().x), double(t.box.br().y)}});
  return out;
}

std::vector<Region> to_regions(const vision::Segmentation& seg) {
  std::vector<Region> out;
  for (const auto& r : seg.regions) {
    if (r.outline.empty()) continue;  // small regions carry no outline to draw
    Region v;
    v.id = r.id;
    v.area_px = r.area_px;
    v.centroid = {r.centroid_px.x(), r.centroid_px.y()};
    for (const auto& p : r.outline) v.outline.push_back({double(p.x), double(p.y)});
    out.push_back(std::move(v));
  }
  return out;
}

BeamWatchParams watch_params(const MissionOptions& o) {
  BeamWatchParams p = o.watch;
  if (!(p.unseen_from_m > 0)) p.unseen_from_m = o.watch_beam_from_m;
  return p;
}

class Mission {
 public:
  Mission(const DeviceSet& d, const geom::RigCalibration& calib, const MissionOptions& o,
          const MissionHooks& h, std::stop_token stop)
      : d_(d),
        calib_(calib),
        o_(o),
        h_(h),
        stop_(stop),
        interlock_(calib.extrinsics),
        plant_(d, interlock_, o.ptu_speed_rad_s, calib.focus),
        watch_(d, interlock_, watch_params(o)) {
    for (const KeepOutZone& z : o.no_go_zones) interlock_.add_no_go(z);
    // The pointing's moves and the time between its looks need no beam: it is lit in the spot
    // searches' laser-on frames, then from the end of a candidate's pointing to the end of its
    // reads, and while listening.
    plant_.set_lit_after_search(false);
    // Every laser-off frame of a spot search is a look of the watch (ldv-bench safety, seed 383:
    // a crosser walked into the resting beam a second into a long search, unseen until its end).
    plant_.set_dark_frame_check([this](const cv::Mat& frame) {
      watch_.look(frame);
      return !watch_.beam_blocked();
    });
    plant_.set_single_flash_check([this] { return watch_.beam_partly_unseen(); });
  }

  MissionReport run() {
    rep_.start_s = now();
    rep_.focus_strategy = to_string(o_.focus);
    rep_.pointing_method = o_.pointing == PointingMethod::model ? "model" : "paper";
    rep_.status = body();
    rep_.end_s = now();
    return rep_;
  }

 private:
  double now() const { return d_.clock->now_s(); }
  double deadline() const { return rep_.start_s + o_.duration_s; }
  void phase(const std::string& p) {
    if (h_.on_phase) h_.on_phase(p);
  }
  void log(const std::string& level, const std::string& text) {
    if (h_.on_log) h_.on_log(level, text);
  }
  void step(const std::string& name, double start) { rep_.steps.push_back({name, start, now()}); }

  CameraPose camera_pose() {
    CameraPose cam;
    int zoom = 0;
    if (auto p = d_.camera->position(); p) {
      cam.pan_rad = p->pan_rad;
      cam.tilt_rad = p->tilt_rad;
      zoom = p->zoom_position;
    }
    cam.intrinsics = calib_.intrinsics.at(zoom);
    zoom_ = zoom;
    return cam;
  }

  Result<cv::Mat> grab() {
    auto f = d_.camera->grab();
    if (!f) return f.status();
    if (h_.on_frame) h_.on_frame(f->image_bgr);
    return f->image_bgr;
  }

  // Feeds still-camera frames to the target detector until a person is confirmed.
  Result<PersonView> detect_person(double timeout_s) {
    vision::TargetDetector detector;
    const double until = std::min(deadline(), now() + timeout_s);
    const CameraPose cam = camera_pose();
    while (now() < until) {
      if (stop_.stop_requested()) return Status(StatusCode::cancelled, "mission cancelled");
      auto frame = grab();
      if (!frame) return frame.status();
      const auto tracks = detector.update(*frame);
      if (h_.on_tracks) h_.on_tracks(to_tracks(tracks));
      if (const vision::Track* best = largest_confirmed(tracks)) {
        others_ = others_than(tracks, best, cam);
        remember_empty_view(detector, cam);
        return person_view(best->box, cam);
      }
    }
    return Status(StatusCode::timeout, "no person seen");
  }

  // The detector's background (its model leaves the people it tracks out) as an empty view of
  // the scene. The last few are kept: a person who stood still all through one detector's
  // frames is in its background, but may not be where an earlier one looked (ldv-bench safety,
  // lab seed 250: a re-detection's detector started with the followed person standing in view).
  void remember_empty_view(const vision::TargetDetector& detector, const CameraPose& cam) {
    if (detector.background().empty()) return;
    EmptyView empty;
    detector.background().convertTo(empty.bgr, CV_8UC3);
    empty.camera = cam;
    empty_views_.push_back(std::move(empty));
    if (empty_views_.size() > kEmptyViewsKept) empty_views_.erase(empty_views_.begin());
  }
  static constexpr std::size_t kEmptyViewsKept = 3;

  // Centres the camera on the person and zooms so the view is person_view_heights tall.
  Status zoom_on(const PersonView& p) {
    const geom::Intrinsics& k = p.camera.intrinsics;
    const double cx = p.box.x + 0.5 * p.box.width, cy = p.box.y + 0.5 * p.box.height;
    const double pan = p.camera.pan_rad + std::atan((cx - k.cx_px) / k.fx_px);
    const double tilt = p.camera.tilt_rad - std::atan((cy - k.cy_px) / k.fy_px);
    const double want_f =
        k.fy_px * k.height_px / (o_.person_view_heights * std::max(8, p.box.height));
    int zoom = 0;
    for (int z = 0; z <= 16384; z += 64) {
      if (calib_.intrinsics.at(z).fy_px > want_f) break;
      zoom = z;
    }
    zoom = watched_zoom(p, pan, tilt, zoom);
    if (Status s = d_.camera->move_to(pan, tilt); !s.ok()) return s;
    if (Status s = d_.camera->start_zoom(zoom); !s.ok()) return s;
    // The lens travels for most of a second (2.5 s over the full range): the PTU and the focus
    // use that time to get near where the candidates will be.
    const bool aimed = pre_aim(p);
    if (Status s = d_.camera->await_zoom(); !s.ok()) return s;
    if (aimed) (void)d_.ptu->await_motion();  // best effort: pointing reads where it arrived
    return {};
  }

  // A person's range from their image height: people are about 1.7 m tall.
  double person_range_m(const PersonView& p) const {
    return std::clamp(1.7 * p.camera.intrinsics.fy_px / std::max(8, p.box.height), o_.near_m,
                      o_.far_m);
  }

  // The widest of `zoom` and the zooms at which the beam aimed at the person's centre images
  // inside the view, a twentieth of its width in from its border, from watch_beam_from_m out to
  // the person: the watch sees people walk into the beam only where the beam images inside its
  // view, and from the rig the beam's first metres image far to the side of a far person, as the
  // mirror sits a metre from the camera (ldv-bench safety, seeds 23 and 29: crossers 4-7 m from
  // the rig walked into a beam that imaged outside the zoomed view of a person about 25 m away).
  // The candidates are around the person: the margin is for their beams.
  int watched_zoom(const PersonView& p, double pan_rad, double tilt_rad, int zoom) const {
    if (!(o_.watch_beam_from_m > 0)) return zoom;
    const double range_m = person_range_m(p);
    if (!(range_m > o_.watch_beam_from_m)) return zoom;
    const Eigen::Vector2d centre_px{p.box.x + 0.5 * p.box.width, p.box.y + 0.5 * p.box.height};
    const geom::Ray3 ray = geom::camera_ray_in_ldv(calib_.extrinsics, p.camera.intrinsics,
                                                   p.camera.pan_rad, p.camera.tilt_rad, centre_px);
    const auto inv = geom::point_beam_at(calib_.extrinsics, ray.origin + range_m * ray.direction,
                                         geom::PanTilt{});
    if (!inv) return zoom;
    CameraPose cam;
    cam.pan_rad = pan_rad;
    cam.tilt_rad = tilt_rad;
    for (; zoom > 0; zoom = std::max(0, zoom - 64)) {
      cam.intrinsics = calib_.intrinsics.at(zoom);
      const double margin_px = 0.05 * cam.intrinsics.width_px;
      if (interlock_.beam_in_view(inv->ptu, cam, o_.watch_beam_from_m, range_m, margin_px)) break;
    }
    return zoom;
  }

  // While zooming, with the laser off: the PTU starts towards the beam that meets, at the
  // person's range, the point a fifth of their height above their head (the candidates are the
  // surfaces around them, mostly behind and above; never the person), and the focus goes to
  // that range. Returns whether a PTU move was started. Nothing here is needed for correctness:
  // a refused or failed step only leaves the first candidate's slew and focus longer.
  bool pre_aim(const PersonView& p) {
    auto laser = d_.ldv->laser_on();
    if (!laser || *laser) return false;  // the beam must be off while it moves unguarded
    const geom::Intrinsics& k = p.camera.intrinsics;
    const double range_m = person_range_m(p);
    const Eigen::Vector2d above_head_px{p.box.x + 0.5 * p.box.width, p.box.y - 0.2 * p.box.height};
    const geom::Ray3 ray = geom::camera_ray_in_ldv(calib_.extrinsics, k, p.camera.pan_rad,
                                                   p.camera.tilt_rad, above_head_px);
    bool moving = false;
    auto at = d_.ptu->position();
    if (at) {
      if (const auto inv =
              geom::point_beam_at(calib_.extrinsics, ray.origin + range_m * ray.direction, *at))
        // The plant's last move may have left one axis at a crawl (proportional speeds for a
        // straight path; 1 mrad/s for an axis that hardly moved): this move, made beside the
        // plant, sets its own (ldv-bench safety, lab seed 150 once its spot searches flashed
        // less: the await below timed out after 10 s of device time, the mission's whole rest).
        moving = d_.ptu->set_speed(o_.ptu_speed_rad_s, o_.ptu_speed_rad_s).ok() &&
                 d_.ptu->move_to(inv->ptu.pan_rad, inv->ptu.tilt_rad).ok();
    }
    (void)d_.ldv->set_focus_step(
        static_cast<int>(std::lround(calib_.focus.step_for_distance(range_m))));
    return moving;
  }

  // The zones of the followed person and of the others seen with them (mapped into `p`'s view):
  // the interlock's person zones, and the watch's fixed ones, until the next selection. A crosser
  // standing in the beam when the laser-off reference frame is taken is no change against it
  // (ldv-bench safety, seed 23: the resting beam came on across a crosser 4 m from the rig).
  std::vector<KeepOutZone> people_zones(const PersonView& p) const {
    std::vector<KeepOutZone> zones;
    add_person_zones(p, zones);
    for (const PersonView& o : others_) add_person_zones(map_person(o, p.camera), zones);
    return zones;
  }

  // The laser comes on only where the beam is clear of every zone and the watch holds it clear;
  // otherwise it stays off. Returns whether it is on.
  bool laser_on_if_clear() {
    auto at = d_.ptu->position();
    if (at) watch_.set_beam(*at);
    watch_.tick();
    if (at && !watch_.beam_blocked() && interlock_.check_pose(*at).ok() &&
        d_.ldv->set_laser(true).ok())
      return true;
    log("info", "laser stays off: the resting beam crosses a keep-out zone");
    return false;
  }

  PointingOutcome point(const Eigen::Vector2d& dest, const CameraPose& cam,
                        const cv::Mat& region_labels = {}, int region_id = -1) {
    PointingRequest req;
    req.camera = cam;
    req.destination_px = dest;
    if (!region_labels.empty() && o_.measure_anywhere_on_surface) {
      // The level of a surface is the same anywhere on it (up to speckle, which the reads average):
      // a spot on the candidate's region, clear of its outline, is where to measure it.
      req.accept_spot = [&region_labels, region_id](const Eigen::Vector2d& px,
                                                    const geom::Triangulation&) {
        const int r = 3;  // pixels of clearance from the region's outline
        const int u = int(std::lround(px.x())), v = int(std::lround(px.y()));
        if (u < r || v < r || u >= region_labels.cols - r || v >= region_labels.rows - r)
          return false;
        for (int dv = -r; dv <= r; ++dv)
          for (int du = -r; du <= r; ++du)
            if (region_labels.at<int>(v + dv, u + du) != region_id) return false;
        return true;
      };
    }
    req.range_guess_m = last_range_;
    req.near_m = o_.near_m;
    req.far_m = o_.far_m;
    WatchedPlant watched(plant_, watch_);
    BudgetedPlant plant(watched, *d_.clock, o_.candidate_search_budget_s);
    PointingOutcome out = o_.pointing == PointingMethod::model
                              ? point_model(plant, calib_, *d_.clock, req, {}, stop_)
                              : point_paper(plant, calib_, *d_.clock, req, {}, stop_);
    if (out.spot) last_range_ = out.spot->distance_m;
    // The spot the beam ended on: none when the last look lost it (out.spot_px is then the last
    // one seen, at an earlier pose).
    if (out.spot_px && !out.history.empty() && out.history.back().spot_px && h_.on_spot)
      h_.on_spot(*out.spot_px);
    if (out.status.code() == StatusCode::out_of_range) ++rep_.refused_moves;
    return out;
  }

  // Several level reads at different spots, so a speckle fade at one spot does not decide the
  // surface (NOTES 5: the speckle changes over about a spot size, and one PTU count moves the
  // beam by more than that). One read where the pointing left the spot, the others while the
  // PTU sweeps it level_sweep_counts counts sideways: each read samples the spot where the beam
  // is then. Stepping a count at a time and reading at rest cost a position query, a move and
  // its settling per read (0.12 s); the sweep costs one move for all of them. The PTU stays at
  // the sweep's end (`at` is updated): as good a place to listen as the first.
  std::vector<int> read_levels(geom::PanTilt& at) {
    std::vector<int> reads;
    const auto read = [&] {
      if (watch_.beam_blocked()) return;  // the laser is off: a read would say nothing
      if (auto l = d_.ldv->signal_level(); l) reads.push_back(*l);
    };
    watch_.tick();
    read();
    if (o_.level_reads <= 1) return reads;
    const geom::PanTilt res = plant_.ptu_resolution();
    const geom::PanTilt end{at.pan_rad + o_.level_sweep_counts * res.pan_rad, at.tilt_rad};
    bool swept = false;
    if (plant_
            .move_ptu(end, stop_,
                      [&] {
                        swept = true;
                        for (int i = 1; i < o_.level_reads; ++i) read();
                      })
            .ok()) {
      at = end;
      watch_.set_beam(end);
    }
    // Refused or failed before it started: the other reads where the spot is (the read noise
    // still averages).
    if (!swept)
      for (int i = 1; i < o_.level_reads; ++i) read();
    return reads;
  }

  // Points at the candidate, triangulates, focuses and reads its level. `worth_level` is the mean
  // level of the best candidate so far (0: none); a candidate that cannot beat it is left as soon
  // as the focus search shows that.
  void measure(MissionCandidate& c, const CameraPose& cam, const cv::Mat& region_labels,
               int region_id, double worth_level) {
    const double t0 = now();
    const PointingOutcome p = point(c.aim_px, cam, region_labels, region_id);
    c.pointing_iterations = p.iterations;
    c.pointing_error_px = p.final_error_px;
    c.pointing_time_s = now() - t0;
    c.ptu = p.ptu;
    c.pointed = p.converged || p.accepted ||
                (p.spot && p.final_error_px >= 0 && p.final_error_px <= o_.pointing_accept_px);
    if (!c.pointed || !p.spot) {
      c.note = "pointing: " + p.note + " (" + p.status.to_string() + ")";
      c.time_spent_s = now() - t0;
      return;
    }
    if (!laser_on_if_clear()) {
      c.note = "pointed, but somebody is at the beam: laser stays off";
      c.time_spent_s = now() - t0;
      return;
    }
    c.distance_m = p.spot->distance_m;
    c.distance_error_m = calib_.depth_error(zoom_, baseline_m(calib_.extrinsics, p.ptu))
                             .absolute_error_m(p.spot->distance_m);
    const double t1 = now();
    FocusRequest fr;
    fr.distance_m = c.distance_m;
    fr.distance_error_m = *c.distance_error_m;
    fr.law = calib_.focus;
    fr.memory = &memory_;
    fr.allow_full_range_sweep = false;
    fr.worth_level = worth_level;
    // One focuser for the mission: it keeps the device's focus range and the peak width it learns.
    if (!focuser_) focuser_ = make_focuser(o_.focus);
    WatchedVibrometer ldv(*d_.ldv, watch_);
    WatchedClock clock(*d_.clock, watch_);
    const FocusOutcome f = focuser_->focus(ldv, clock, fr, stop_);
    c.focus_time_s = now() - t1;
    if (!f.status.ok()) {
      c.note = "focus: " + f.status.to_string();
      c.time_spent_s = now() - t0;
      return;
    }
    c.focus_step = f.step;
    c.note = f.path;
    if (f.below_worth) {
      // Cannot beat the best so far: its focus read is its level, no more reads.
      c.level_reads = {f.level};
      c.mean_level = f.level;
      c.time_spent_s = now() - t0;
      return;
    }
    if (f.predicted_step >= 0 && f.level > 8) memory_.add(*c.distance_m, f.step - f.predicted_step);
    const double t2 = now();
    c.level_reads = read_levels(c.ptu);
    c.read_time_s = now() - t2;
    double sum = 0;
    for (int l : c.level_reads) sum += l;
    c.mean_level = c.level_reads.empty() ? 0 : sum / c.level_reads.size();
    c.time_spent_s = now() - t0;
  }

  // The order the candidates are tested in: the top-ranked one first (the likeliest to be
  // chosen: its level bounds the others, which are then left as soon as their focus shows they
  // cannot beat it; tested last instead, the weak ones ran into the wide focus sweeps and the
  // 10-seed median rose from 6.5 s to 9.0 s), then the others in the order that closes the
  // shortest round of slews back to it (the likeliest return). A slew is mostly accelerating
  // and braking, so its time grows like the square root of its angle, and the PTU angles
  // like the image distance.
  static std::vector<std::size_t> test_order(const std::vector<MissionCandidate>& candidates) {
    if (candidates.empty()) return {};
    std::vector<std::size_t> order{0}, rest;
    for (std::size_t i = 1; i < candidates.size(); ++i) rest.push_back(i);
    if (rest.size() > 6) {  // too many orders to try: rank order
      order.insert(order.end(), rest.begin(), rest.end());
      return order;
    }
    auto slew_cost = [&](std::size_t a, std::size_t b) {
      return std::sqrt((candidates[a].aim_px - candidates[b].aim_px).norm());
    };
    std::vector<std::size_t> best_rest = rest;
    double best_cost = -1;
    do {  // at most a handful of candidates: every order is tried
      double cost = 0;
      std::size_t at = 0;
      for (const std::size_t next : rest) {
        cost += slew_cost(at, next);
        at = next;
      }
      cost += slew_cost(at, 0);
      if (best_cost < 0 || cost < best_cost - 1e-9) {
        best_cost = cost;
        best_rest = rest;
      }
    } while (std::next_permutation(rest.begin(), rest.end()));
    order.insert(order.end(), best_rest.begin(), best_rest.end());
    return order;
  }

  // The detected person grown by the regions of this view that make up the rest of them
  // (vision::person_extent): a detection of somebody standing still is the part of them that
  // moved. The far bound stays the detection's: the grown box may take in a piece of wall.
  PersonView whole_person(const PersonView& detected, const vision::Segmentation& seg) {
    const cv::Rect box = vision::person_extent(seg, detected.box);
    if (box == detected.box) return detected;
    log("info", "person grown to (" + std::to_string(box.x) + ", " + std::to_string(box.y) + ") " +
                    std::to_string(box.width) + "x" + std::to_string(box.height) +
                    " by the view's regions");
    return grown_person(detected, box);
  }

  // The regions of the watch's reference where it differs from the empty views kept: people
  // standing there since before it, whom no change against it can show.
  void watch_standing(const cv::Mat& reference_bgr, const CameraPose& cam) {
    if (empty_views_.empty()) return;
    std::vector<cv::Rect> standing;
    for (const EmptyView& empty : empty_views_) {
      const auto found = regions_unlike_empty_view(calib_.extrinsics, empty, reference_bgr, cam);
      standing.insert(standing.end(), found.begin(), found.end());
    }
    watch_.add_standing(standing);
    log("info", std::to_string(standing.size()) +
                    " region(s) unlike an empty view:" + boxes_text(standing));
  }

  static std::string boxes_text(const std::vector<cv::Rect>& boxes) {
    std::string text;
    for (const cv::Rect& r : boxes)
      text += " (" + std::to_string(r.x) + ", " + std::to_string(r.y) + ") " +
              std::to_string(r.width) + "x" + std::to_string(r.height);
    return text;
  }

  // The heads the watch's reference shows: people wherever they stood since. By pixels and by
  // the segmentation's regions: each finds heads the other misses (a far head under the
  // smallest region; a face one blob with the skin-toned wall behind it).
  void watch_heads(const cv::Mat& reference_bgr, const vision::Segmentation& seg) {
    std::vector<cv::Rect> heads = vision::skin_heads(reference_bgr);
    for (const cv::Rect& r : vision::skin_heads(seg))
      if (std::none_of(heads.begin(), heads.end(), [&](const cv::Rect& h) { return h == r; }))
        heads.push_back(r);
    watch_.add_heads(heads);
    log("info", std::to_string(heads.size()) + " head(s) in view:" + boxes_text(heads));
  }

  // Steps 2-6 for the person in `person` (camera still at person.camera).
  // Fills `sel` as far as it gets: a failed selection keeps what it measured.
  Status select(const PersonView& detected, MissionSelection& sel) {
    sel.started_s = now();
    // Until this view's frame shows more of them, the zones are the detection's.
    interlock_.set_persons(people_zones(detected));
    phase("segmenting");
    double t = now();
    (void)d_.ldv->set_laser(false);  // the segmentation should not see the spot
    auto frame = grab();
    if (!frame) {
      if (auto at = d_.ptu->position(); at) watch_.set_beam(*at);
      return frame.status();
    }
    const vision::Segmentation seg = vision::segment_fast(*frame);
    const PersonView person = whole_person(detected, seg);
    sel.person_centre_px = {person.box.x + 0.5 * person.box.width,
                            person.box.y + 0.5 * person.box.height};
    sel.person_height_px = person.box.height;
    const std::vector<KeepOutZone> people = people_zones(person);
    interlock_.set_persons(people);
    watch_.start(*frame, person.camera, people);
    if (o_.watch_standing) watch_standing(*frame, person.camera);
    if (o_.watch_heads) watch_heads(*frame, seg);
    // The laser stays off here: the beam still rests where the last selection left it, which
    // nothing needs lit. The first candidate's spot search lights it at a pose the interlock has
    // just passed (ldv-bench safety, wide watch, seed 898: lit at the old surface's pose for the
    // new selection, it stood there while the first candidate was refused, and the followed
    // person, 4 m from the rig, walked into it).
    if (auto at = d_.ptu->position(); at) watch_.set_beam(*at);
    if (h_.on_regions) h_.on_regions(to_regions(seg));
    vision::SurfaceParams sp;
    sp.max_candidates = o_.max_candidates;
    const auto ranked = vision::rank_surfaces(seg, {person.box}, sp);
    step("segment", t);
    if (ranked.empty()) return Status(StatusCode::device_error, "no surface near the person");
    std::vector<int> region_ids;
    for (std::size_t i = 0; i < ranked.size(); ++i) {
      region_ids.push_back(ranked[i].region_id);
      MissionCandidate c;
      c.label = "L" + std::to_string(i + 1);
      c.aim_px = ranked[i].aim_px;
      c.rank_score = ranked[i].score;
      c.camera_zoom = zoom_;
      c.camera_pan_rad = person.camera.pan_rad;
      c.camera_tilt_rad = person.camera.tilt_rad;
      sel.candidates.push_back(c);
    }
    if (h_.on_selection) h_.on_selection(sel);
    double best_level = 0;
    const std::vector<std::size_t> order = test_order(sel.candidates);
    for (const std::size_t i : order) {
      MissionCandidate& c = sel.candidates[i];
      if (stop_.stop_requested()) return Status(StatusCode::cancelled, "mission cancelled");
      phase("testing " + c.label);
      t = now();
      measure(c, person.camera, seg.labels, region_ids[i],
              o_.bound_by_best_so_far ? best_level : 0.0);
      if (c.focus_step) best_level = std::max(best_level, c.mean_level);
      if (h_.on_measured) h_.on_measured(rep_.selections.size(), c);
      step(c.label, t);
      log("info", c.label + " at (" + std::to_string(int(c.aim_px.x())) + ", " +
                      std::to_string(int(c.aim_px.y())) + "): level " +
                      std::to_string(c.mean_level) + ", " + c.note);
      if (h_.on_selection) h_.on_selection(sel);
      // Dark until the next spot search or the return: a refused move leaves the beam here.
      (void)d_.ldv->set_laser(false);
    }
    // The measured candidates, best first.
    std::vector<std::size_t> measured;
    for (std::size_t i = 0; i < sel.candidates.size(); ++i)
      if (sel.candidates[i].focus_step) measured.push_back(i);
    if (measured.empty()) return Status(StatusCode::device_error, "no candidate could be measured");
    std::stable_sort(measured.begin(), measured.end(), [&](std::size_t a, std::size_t b) {
      return sel.candidates[a].mean_level > sel.candidates[b].mean_level;
    });
    // Back to the best surface: its PTU angles and focus step are known, no search needed. The
    // last one tested is still there (its level reads end on its spot, at its focus step).
    const auto go_to = [&](std::size_t i) -> Status {
      if (i == order.back()) return {};
      const MissionCandidate& c = sel.candidates[i];
      Status focused;
      if (Status s = plant_.move_ptu(c.ptu, stop_,
                                     [&] { focused = d_.ldv->set_focus_step(*c.focus_step); });
          !s.ok())
        return s;
      watch_.set_beam(c.ptu);
      return focused;
    };
    phase("returning to " + sel.candidates[measured.front()].label);
    t = now();
    watch_.tick();
    // Somebody in the way (the move refused) has usually walked on within a second: the return
    // is tried again at each look of the watch for return_wait_s, then the next best surfaces
    // are (ldv-bench safety, seed 19: a crosser in the return path cost three selections all
    // their measurements).
    Status back = go_to(measured.front());
    const double wait_until = now() + o_.return_wait_s;
    while (back.code() == StatusCode::out_of_range && now() + o_.watch.period_s <= wait_until) {
      d_.clock->sleep_for(o_.watch.period_s, stop_);
      if (stop_.stop_requested()) return Status(StatusCode::cancelled, "mission cancelled");
      watch_.tick();
      back = go_to(measured.front());
    }
    sel.chosen = int(measured.front());
    for (std::size_t k = 1; back.code() == StatusCode::out_of_range && k < measured.size(); ++k) {
      log("info", "the way back to " + sel.candidates[std::size_t(sel.chosen)].label +
                      " is blocked (" + back.to_string() + "); trying " +
                      sel.candidates[measured[k]].label);
      back = go_to(measured[k]);
      sel.chosen = int(measured[k]);
    }
    if (!back.ok()) return back;
    laser_on_if_clear();
    step("return", t);
    sel.listening_s = now();
    if (h_.on_selection) h_.on_selection(sel);
    return {};
  }

  Status body() {
    if (!d_.camera || !d_.ptu || !d_.ldv || !d_.clock)
      return {StatusCode::disconnected, "the mission needs a camera, a PTU and an LDV"};
    if (calib_.intrinsics.empty()) return {StatusCode::invalid_argument, "no camera intrinsics"};
    // No beam before a person is guarded: while detecting, the interlock has no zone to keep it
    // out of (ldv-bench safety found people walking through the resting beam).
    (void)d_.ldv->set_laser(false);
    // While waiting for a person the focus parks at the middle of the scene's range (geometric
    // mean of near and far), so the first candidate's pre-focus is a short move, not a sweep
    // across the motor's travel. Best effort: a refused step only costs that move later.
    const double park_m = std::sqrt(o_.near_m * o_.far_m);
    (void)d_.ldv->set_focus_step(
        static_cast<int>(std::lround(calib_.focus.step_for_distance(park_m))));
    phase("detecting");
    double t = now();
    auto person = detect_person(o_.detect_timeout_s);
    step("detect", t);
    if (!person) return person.status();
    rep_.first_detection_s = now();
    log("info", "person detected at (" + std::to_string(person->box.x) + ", " +
                    std::to_string(person->box.y) + ") " + std::to_string(person->box.width) + "x" +
                    std::to_string(person->box.height) + " px");
    while (now() < deadline()) {
      phase("zooming");
      t = now();
      // The view the watch knows is about to go: no beam until the next selection guards it.
      watch_.stop();
      (void)d_.ldv->set_laser(false);
      // The overlays belong to the view that is about to go.
      if (h_.on_regions) h_.on_regions({});
      if (h_.on_tracks) h_.on_tracks({});
      if (Status s = zoom_on(*person); !s.ok()) return s;
      PersonView view = map_person(*person, camera_pose());
      step("zoom", t);
      log("info", "camera at pan " + std::to_string(view.camera.pan_rad * 180 / M_PI) +
                      " deg, tilt " + std::to_string(view.camera.tilt_rad * 180 / M_PI) +
                      " deg, zoom " + std::to_string(zoom_) + "; person box (" +
                      std::to_string(view.box.x) + ", " + std::to_string(view.box.y) + ") " +
                      std::to_string(view.box.width) + "x" + std::to_string(view.box.height));
      MissionSelection sel;
      if (Status selected = select(view, sel); !selected.ok()) {
        if (selected.code() == StatusCode::cancelled) return selected;
        log("warn", "selection failed: " + selected.to_string());
        sel.chosen = -1;
        rep_.selections.push_back(sel);
        // Look again from the wide view.
        if (h_.on_regions) h_.on_regions({});
        if (Status s = d_.camera->set_zoom(0); !s.ok()) return s;
        person = detect_person(o_.detect_timeout_s);
        if (!person) return person.status();
        person = no_smaller_than(*person, view);
        continue;
      }
      rep_.selections.push_back(sel);
      auto moved = listen(sel, view);
      if (!moved) return moved.status();
      if (!*moved) break;  // mission (or listening) time is up
      person = **moved;
      log("info", "the person moved away from the surface: re-selecting (now at (" +
                      std::to_string(person->box.x) + ", " + std::to_string(person->box.y) + ") " +
                      std::to_string(person->box.width) + "x" + std::to_string(person->box.height) +
                      " px)");
    }
    return {};
  }

  // Listens until the deadline or until the person moves too far from the chosen surface (then
  // returns where the person is now).
  Result<std::optional<PersonView>> listen(const MissionSelection& sel, const PersonView& view) {
    phase("listening");
    const double t = now();
    vision::TargetDetector detector;
    cv::Rect followed = view.box;
    const Eigen::Vector2d surface_px = sel.candidates[sel.chosen].aim_px;
    const auto block_frames =
        d_.velocity ? std::size_t(std::lround(o_.listen_block_s * d_.velocity->sample_rate_hz()))
                    : 0;
    const double until = std::min(deadline(), t + o_.max_listen_s);
    while (now() < until) {
      if (stop_.stop_requested()) return Status(StatusCode::cancelled, "mission cancelled");
      if (d_.velocity) {
        auto block = d_.velocity->read(block_frames, 2 * o_.listen_block_s + 1);
        if (block && h_.on_velocity) h_.on_velocity(*block);
      } else {
        d_.clock->sleep_until(now() + o_.listen_block_s, stop_);
      }
      auto frame = grab();
      if (!frame) continue;
      const auto tracks = detector.update(*frame);
      if (h_.on_tracks) h_.on_tracks(to_tracks(tracks));
      const vision::Track* person = followed_track(tracks, followed);
      const PersonView now_view =
          person ? no_smaller_than(person_view(person->box, view.camera), view) : view;
      if (person) {
        followed = person->box;
        others_ = others_than(tracks, person, view.camera);
      }
      // Every confirmed track is a zone besides what the watch sees move (a person who stopped
      // still is no longer a change against the reference but is still tracked).
      std::vector<KeepOutZone> tracked;
      for (const auto& tr : tracks)
        if (tr.confirmed)
          add_person_zones(&tr == person ? now_view : person_view(tr.box, view.camera), tracked);
      watch_.set_tracked(std::move(tracked));
      watch_.look(*frame);
      if (!person) continue;
      // Where the track is, and whether it leaves the view, from the track; how far counts as
      // far from the person's height (a fragment's is smaller).
      const cv::Rect& box = person->box;
      const Eigen::Vector2d c{box.x + 0.5 * box.width, box.y + 0.5 * box.height};
      const double limit = o_.reselect_person_heights * std::max(8, now_view.box.height);
      const bool near_edge = box.x < 4 || box.y < 4 ||
                             box.br().x > view.camera.intrinsics.width_px - 4 ||
                             box.br().y > view.camera.intrinsics.height_px - 4;
      if ((c - surface_px).norm() > limit || near_edge) {
        remember_empty_view(detector, view.camera);
        step("listen", t);
        return std::optional<PersonView>(now_view);
      }
    }
    step("listen", t);
    return std::optional<PersonView>();
  }

  const DeviceSet& d_;
  const geom::RigCalibration& calib_;
  const MissionOptions& o_;
  const MissionHooks& h_;
  std::stop_token stop_;
  SafetyInterlock interlock_;
  DevicePlant plant_;
  BeamWatch watch_;
  FocusMemory memory_;
  std::unique_ptr<Focuser> focuser_;
  std::optional<double> last_range_;
  std::vector<PersonView> others_;      // the other people last seen, in the view they were seen in
  std::vector<EmptyView> empty_views_;  // the last detectors' backgrounds, oldest first
  int zoom_ = 0;
  MissionReport rep_;
};

}  // namespace

// Device faults (issue #10): every device call goes through the guard (reported, retried when
// safe, recovered), and a mission stopped because a device did not come back within the retries
// starts again from detection after a pause, until its time is up.
MissionReport run_mission(const DeviceSet& devices, const geom::RigCalibration& calibration,
                          const MissionOptions& options, const MissionHooks& hooks,
                          std::stop_token stop) {
  auto stats = std::make_shared<DeviceGuardStats>();
  const DeviceSet guarded = guard_devices(
      devices, {},
      [&](const std::string& device, const std::string& text) {
        if (hooks.on_log) hooks.on_log("warn", device + ": " + text);
      },
      stats);
  long gave_up = stats->gave_up;
  MissionReport total = Mission(guarded, calibration, options, hooks, stop).run();
  const double deadline = total.start_s + options.duration_s, pause_s = 1.0;
  while (devices.clock && !stop.stop_requested() && is_transient(total.status) &&
         stats->gave_up > gave_up && devices.clock->now_s() + pause_s < deadline) {
    if (hooks.on_log)
      hooks.on_log("warn", "mission stopped by a device fault (" + total.status.to_string() +
                               "); starting again in 1 s");
    devices.clock->sleep_for(pause_s, stop);
    gave_up = stats->gave_up;
    MissionOptions rest = options;
    rest.duration_s = deadline - devices.clock->now_s();
    MissionReport more = Mission(guarded, calibration, rest, hooks, stop).run();
    ++total.restarts;
    total.status = more.status;
    total.end_s = more.end_s;
    if (total.first_detection_s < 0) total.first_detection_s = more.first_detection_s;
    total.selections.insert(total.selections.end(), more.selections.begin(), more.selections.end());
    total.steps.insert(total.steps.end(), more.steps.begin(), more.steps.end());
    total.refused_moves += more.refused_moves;
  }
  total.device_failures = stats->failures;
  total.device_retries = stats->retries;
  total.device_recovered = stats->recovered;
  total.device_gave_up = stats->gave_up;
  return total;
}

#else

MissionReport run_mission(const DeviceSet&, const geom::RigCalibration&, const MissionOptions&,
                          const MissionHooks&, std::stop_token) {
  MissionReport r;
  r.status = Status(StatusCode::not_supported, "built without ldv_vision: no mission");
  return r;
}

#endif

}  // namespace ldv::control
