#include "ldv/control/beam_watch.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <string>

#include "channel_change.h"

namespace ldv::control {

std::vector<cv::Rect> changed_regions(const cv::Mat& reference_bgr, const cv::Mat& frame_bgr,
                                      const BeamWatchParams& params) {
  std::vector<cv::Rect> out;
  if (reference_bgr.empty() || frame_bgr.size() != reference_bgr.size() ||
      frame_bgr.type() != reference_bgr.type())
    return out;
  cv::Mat diff;
  cv::absdiff(frame_bgr, reference_bgr, diff);
  cv::Mat changed = changed_in_any_channel(diff, params.changed_grey_levels);
  cv::morphologyEx(changed, changed, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  // Limbs, a shirt and trousers of one person are one region.
  cv::dilate(changed, changed, cv::getStructuringElement(cv::MORPH_RECT, {9, 9}));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(changed, labels, stats, centroids, 8, CV_32S);
  for (int i = 1; i < n; ++i) {
    // The dilation added about 4 px around each region: judge the area without it.
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const int area = stats.at<int>(i, cv::CC_STAT_AREA) - 4 * (w + h);
    if (area < params.min_area_px) continue;
    out.emplace_back(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP), w, h);
  }
  return out;
}

KeepOutZone zone_for_changed_region(const cv::Rect& box, const CameraPose& camera,
                                    const BeamWatchParams& params, bool head_room) {
  // A region cut by the top or bottom of the image belongs to somebody at least as tall as it.
  const bool cut = box.y <= 0 || box.br().y >= camera.intrinsics.height_px;
  const double person_px =
      cut ? std::max<double>(box.height, camera.intrinsics.height_px) : double(box.height);
  const double mx = params.margin_fraction * person_px + 4, my = 4;
  const double up = head_room ? params.head_fraction * box.height : 0.0;
  KeepOutZone z;
  z.rect_px = {box.x - mx, box.y - my - up, box.x + box.width + mx, box.y + box.height + my};
  z.camera = camera;
  // A region cut by the left or right border belongs to somebody who goes on beyond it, whose
  // upper body may lie all outside the view there: the zone goes on past that border and upwards
  // (ldv-bench safety, lab seed 128: the followed person 3.5 m from the rig at the wide view's
  // left border was seen from y = 170 px down, and the spot searches of a candidate flashed the
  // beam onto them 46 px beyond the border, at y = 18 px).
  constexpr double kBeyond = 1e5;
  const bool cut_left = box.x <= 0, cut_right = box.br().x >= camera.intrinsics.width_px;
  if (cut_left) z.rect_px.x0_px = -kBeyond;
  if (cut_right) z.rect_px.x1_px = kBeyond;
  if (cut_left || cut_right) z.rect_px.y0_px = -kBeyond;
  z.far_m = params.tallest_m * camera.intrinsics.fy_px / std::max(4, box.height);
  z.near_m = 0;  // part of a person may be all the camera sees: no near bound
  z.label = "moving";
  return z;
}

namespace {
// Whether a zone was drawn in the view `camera` (its pixels are that view's pixels).
bool drawn_in(const KeepOutZone& z, const CameraPose& camera) {
  return z.camera.pan_rad == camera.pan_rad && z.camera.tilt_rad == camera.tilt_rad &&
         z.camera.intrinsics.fx_px == camera.intrinsics.fx_px;
}

bool contains(const PixelRect& q, double u, double v) {
  return u >= q.x0_px && u <= q.x1_px && v >= q.y0_px && v <= q.y1_px;
}
}  // namespace

KeepOutZone zone_for_head(const cv::Rect& head, const CameraPose& camera,
                          const BeamWatchParams& params) {
  // A person is about 8.5 heads tall and 2.3 heads wide at the shoulders; the blob may be less
  // than the head (a face under hair, a head seen from the side), hence its larger side, and the
  // body reaches down 12 of it (the floor in front of a crosser is no part of them: ldv-bench
  // safety, seed 3, a candidate on the floor 100 px below a standing crosser's feet).
  const double side = std::max(head.width, head.height);
  const double person_px = 8.5 * side;
  const double half_width = 1.5 * side + params.margin_fraction * person_px + 4;
  const double centre = head.x + 0.5 * head.width;
  KeepOutZone z;
  z.rect_px = {centre - half_width, head.y - 0.5 * side - 4, centre + half_width,
               head.y + 12.0 * side + 4};
  z.camera = camera;
  constexpr double kWidestHeadM = 0.3;  // with hair and the blob's error
  z.far_m = kWidestHeadM * camera.intrinsics.fx_px / std::max(2, head.width);
  z.near_m = 0;
  z.label = "head";
  return z;
}

BeamWatch::BeamWatch(const DeviceSet& devices, SafetyInterlock& interlock, BeamWatchParams params)
    : d_(devices), interlock_(interlock), p_(params) {}

void BeamWatch::start(const cv::Mat& reference_bgr, const CameraPose& camera,
                      std::vector<KeepOutZone> fixed) {
  const double now_s = d_.clock ? d_.clock->now_s() : 0.0;
  if (p_.standing_hold_s > 0)
    for (KeepOutZone& z : standing_)
      earlier_standing_.emplace_back(std::move(z), now_s + p_.standing_hold_s);
  std::erase_if(earlier_standing_, [&](const auto& e) { return e.second <= now_s; });
  reference_ = reference_bgr.clone();
  camera_ = camera;
  fixed_ = std::move(fixed);
  view_range_m_.reset();
  for (const KeepOutZone& z : fixed_) {
    if (!(z.near_m > 0) || !std::isfinite(z.far_m) || !(z.far_m > z.near_m)) continue;
    if (!view_range_m_)
      view_range_m_ = {z.near_m, z.far_m};
    else
      view_range_m_ = {std::min(view_range_m_->first, z.near_m),
                       std::max(view_range_m_->second, z.far_m)};
  }
  tracked_.clear();
  standing_.clear();
  blocked_ = false;
  active_ = !reference_.empty();
  last_look_s_ = now_s;
  if (active_ && !earlier_standing_.empty()) interlock_.set_persons(held_zones());
}

void BeamWatch::tick() {
  if (!active_ || in_tick_ || !d_.camera || !d_.clock) return;
  if (d_.clock->now_s() - last_look_s_ < p_.period_s) return;
  in_tick_ = true;
  auto frame = d_.camera->grab();
  if (frame) {
    look(frame->image_bgr);
  } else if (d_.ldv) {
    // Blind: nothing can be proven clear until the camera answers again.
    (void)d_.ldv->set_laser(false);
    blocked_ = true;
    last_look_s_ = d_.clock->now_s();
  }
  in_tick_ = false;
}

std::vector<KeepOutZone> BeamWatch::held_zones() const {
  std::vector<KeepOutZone> zones = fixed_;
  zones.insert(zones.end(), tracked_.begin(), tracked_.end());
  zones.insert(zones.end(), standing_.begin(), standing_.end());
  const double now_s = d_.clock ? d_.clock->now_s() : 0.0;
  for (const auto& [zone, until_s] : earlier_standing_)
    if (now_s < until_s) zones.push_back(zone);
  return zones;
}

KeepOutZone BeamWatch::zone_for(const cv::Rect& region) const {
  KeepOutZone z = zone_for_changed_region(region, camera_, p_, !explained(region));
  if (const KeepOutZone* person = holding_zone(region)) z.near_m = person->near_m;
  return z;
}

void BeamWatch::add_standing(const std::vector<cv::Rect>& regions) {
  if (!active_) return;
  for (const cv::Rect& r : regions) {
    standing_.push_back(zone_for(r));
    standing_.back().label = "standing";
  }
  interlock_.set_persons(held_zones());
}

void BeamWatch::add_heads(const std::vector<cv::Rect>& heads) {
  if (!active_) return;
  std::vector<KeepOutZone> unexplained;
  for (const cv::Rect& r : heads) {
    // A head on somebody found standing, or all inside a detected person's zone, is theirs, and
    // their zone holds them already; a head zone sized from the head alone would keep the beam
    // off far more (ldv-bench safety, seed 21: a crosser's skin-toned shirt, 31 x 76 px, taken
    // for a head, blocked everything within 280 px of it; seed 867: the followed person's head
    // blocked the floor in front of them, 12 head sides down where they are 5 tall).
    const double u = r.x + 0.5 * r.width, v = r.y + 0.5 * r.height;
    const bool on_standing =
        std::any_of(standing_.begin(), standing_.end(),
                    [&](const KeepOutZone& z) { return contains(z.rect_px, u, v); });
    if (on_standing || holding_zone(r)) continue;
    unexplained.push_back(zone_for_head(r, camera_, p_));
  }
  standing_.insert(standing_.end(), unexplained.begin(), unexplained.end());
  interlock_.set_persons(held_zones());
}

void BeamWatch::look(const cv::Mat& frame_bgr) {
  if (!active_) return;
  std::vector<KeepOutZone> zones = held_zones();
  for (const cv::Rect& r : changed_regions(reference_, frame_bgr, p_)) zones.push_back(zone_for(r));
  interlock_.set_persons(std::move(zones));
  ++looks_;
  if (d_.clock) last_look_s_ = d_.clock->now_s();
  if (!d_.ldv) return;
  std::optional<geom::PanTilt> at = beam_;
  if (!at && d_.ptu) {
    if (auto p = d_.ptu->position(); p) at = *p;
  }
  const bool crossing = !at || !interlock_.check_pose(*at).ok() || unwatched(*at);
  if (crossing) {
    (void)d_.ldv->set_laser(false);
    blocked_ = true;
  } else if (blocked_) {
    // Clear again: the laser this watch switched off comes back on.
    if (d_.ldv->set_laser(true).ok()) blocked_ = false;
  }
}

const KeepOutZone* BeamWatch::holding_zone(const cv::Rect& region) const {
  for (const auto* zones : {&fixed_, &tracked_})
    for (const KeepOutZone& z : *zones)
      if (z.near_m > 0 && drawn_in(z, camera_) && contains(z.rect_px, region.x, region.y) &&
          contains(z.rect_px, region.br().x, region.br().y))
        return &z;
  return nullptr;
}

bool BeamWatch::explained(const cv::Rect& region) const {
  const auto holds_top = [&](const KeepOutZone& z) {
    return drawn_in(z, camera_) && contains(z.rect_px, region.x + 0.5 * region.width, region.y);
  };
  return std::any_of(fixed_.begin(), fixed_.end(), holds_top) ||
         std::any_of(tracked_.begin(), tracked_.end(), holds_top);
}

bool BeamWatch::unwatched(geom::PanTilt at) const {
  if (!p_.require_beam_in_view) return false;
  const double near_m =
      std::max(view_range_m_ ? p_.view_near_fraction * view_range_m_->first : 0.0, p_.view_from_m);
  const double far_m = std::max(view_range_m_ ? view_range_m_->second : 0.0, p_.view_to_m);
  if (!(far_m > near_m)) return false;  // no stretch to see
  return !interlock_.beam_in_view(at, camera_, near_m, far_m, p_.view_margin_px);
}

bool BeamWatch::beam_partly_unseen() const {
  if (!active_ || !beam_ || !(p_.unseen_from_m > 0)) return false;
  const double to_m =
      expected_range_m_ ? *expected_range_m_ : (view_range_m_ ? view_range_m_->second : 0.0);
  if (!(to_m > p_.unseen_from_m)) return false;
  return !interlock_.beam_in_view(*beam_, camera_, p_.unseen_from_m, to_m, p_.view_margin_px);
}

void BeamWatch::note_unseen_miss() {
  if (d_.clock) unseen_miss_s_ = d_.clock->now_s();
}

bool BeamWatch::unseen_miss_held() const {
  return unseen_miss_s_ && d_.clock && d_.clock->now_s() - *unseen_miss_s_ < p_.unseen_miss_hold_s;
}

bool BeamWatch::hold_if_unwatched() {
  if (!active_ || !beam_ || !unwatched(*beam_)) return false;
  if (d_.ldv) (void)d_.ldv->set_laser(false);
  blocked_ = true;
  return true;
}

Status WatchedPlant::move_ptu(geom::PanTilt target, std::stop_token stop) {
  watch_.tick();
  const Status s = inner_.move_ptu(target, stop);
  if (s.ok()) {
    watch_.set_beam(target);
  } else if (s.code() != StatusCode::out_of_range) {
    watch_.forget_beam();  // a refused move leaves the PTU where it was; a failed one, unknown
  }
  return s;
}

Result<Eigen::Vector2d> WatchedPlant::find_spot(const geom::EpipolarSegment& search,
                                                std::stop_token stop) {
  watch_.tick();
  // The search switches the laser on: not while somebody is at the beam.
  if (watch_.beam_blocked())
    return Status(StatusCode::out_of_range, "beam watch: somebody is at the beam; no spot search");
  // Nobody walking into a beam outside the view would be seen (nor can the spot be found there).
  if (watch_.hold_if_unwatched())
    return Status(StatusCode::device_error, "beam watch: the beam is outside the watched view");
  const bool partly_unseen = watch_.beam_partly_unseen();
  if (partly_unseen && watch_.unseen_miss_held())
    return Status(StatusCode::device_error,
                  "beam watch: a flash along a path the view does not cover found no spot a "
                  "moment ago (somebody may be there); no spot search along such a path for now");
  auto spot = inner_.find_spot(search, stop);
  if (partly_unseen && !spot && spot.status().code() == StatusCode::device_error)
    watch_.note_unseen_miss();
  return spot;
}

Status WatchedVibrometer::set_laser(bool on) {
  if (on && watch_.beam_blocked())
    return {StatusCode::out_of_range, "beam watch: somebody is at the beam; laser stays off"};
  return inner_.set_laser(on);
}

Result<int> WatchedVibrometer::focus_step() {
  auto at = inner_.focus_step();
  if (at) step_ = *at;
  return at;
}

Status WatchedVibrometer::set_focus_step(int step) {
  watch_.tick();
  const int piece = std::max(1, watch_.params().focus_steps_per_look);
  if (!step_ && watch_.active()) (void)focus_step();  // unknown: a split needs the start
  for (;;) {
    const bool last = !step_ || std::abs(step - *step_) <= piece;
    const int via = last ? step : *step_ + (step > *step_ ? piece : -piece);
    if (Status s = inner_.set_focus_step(via); !s.ok()) {
      step_.reset();
      return s;
    }
    step_ = via;
    if (last) return {};
    watch_.tick();
  }
}

Status WatchedVibrometer::start_autofocus(AutofocusSpan span) {
  watch_.tick();
  step_.reset();  // the device's search moves the lens
  return inner_.start_autofocus(span);
}

Status WatchedVibrometer::start_autofocus_area(int min_step, int max_step) {
  watch_.tick();
  step_.reset();
  return inner_.start_autofocus_area(min_step, max_step);
}

Result<AutofocusStatus> WatchedVibrometer::autofocus_status() {
  watch_.tick();
  return inner_.autofocus_status();
}

Result<int> WatchedVibrometer::signal_level() {
  watch_.tick();
  return inner_.signal_level();
}

bool WatchedClock::sleep_until(double t_s, std::stop_token stop) {
  const double period_s = watch_.params().period_s;
  if (!(period_s > 0)) return inner_.sleep_until(t_s, stop);
  while (inner_.now_s() < t_s) {
    if (!inner_.sleep_until(std::min(t_s, inner_.now_s() + period_s), stop)) return false;
    if (inner_.now_s() < t_s) watch_.tick();
  }
  return true;
}

}  // namespace ldv::control
