#include "ldv/vision/targets.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <opencv2/video/background_segm.hpp>

namespace ldv::vision {

double box_iou(const cv::Rect& a, const cv::Rect& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

namespace {
// foreground_blobs with the closing kernel given (close_px <= 1: no closing, so targets that
// nearly touch stay apart).
std::vector<cv::Rect> blobs_with_closing(const cv::Mat& foreground, int min_area_px,
                                         int merge_gap_px, int close_px);
}  // namespace

std::vector<cv::Rect> foreground_blobs(const cv::Mat& foreground, int min_area_px,
                                       int merge_gap_px) {
  return blobs_with_closing(foreground, min_area_px, merge_gap_px, 7);
}

namespace {
std::vector<cv::Rect> blobs_with_closing(const cv::Mat& foreground, int min_area_px,
                                         int merge_gap_px, int close_px) {
  cv::Mat fg = foreground > 200;  // MOG2 marks shadows 127: not targets
  const cv::Mat k3 = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3));
  cv::morphologyEx(fg, fg, cv::MORPH_OPEN, k3);
  if (close_px > 1)
    cv::morphologyEx(fg, fg, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(close_px, close_px)));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(fg, labels, stats, centroids, 8, CV_32S);
  std::vector<cv::Rect> boxes;
  std::vector<int> areas;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < std::max(4, min_area_px / 8)) continue;  // specks; small parts may still merge
    boxes.emplace_back(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                       stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    areas.push_back(area);
  }
  // Merge boxes closer than the gap (a person whose shirt matches the wall splits in parts).
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t i = 0; i < boxes.size() && !merged; ++i) {
      for (std::size_t j = i + 1; j < boxes.size(); ++j) {
        const cv::Rect grown(boxes[i].x - merge_gap_px, boxes[i].y - merge_gap_px,
                             boxes[i].width + 2 * merge_gap_px, boxes[i].height + 2 * merge_gap_px);
        if ((grown & boxes[j]).empty()) continue;
        boxes[i] |= boxes[j];
        areas[i] += areas[j];
        boxes.erase(boxes.begin() + static_cast<std::ptrdiff_t>(j));
        areas.erase(areas.begin() + static_cast<std::ptrdiff_t>(j));
        merged = true;
        break;
      }
    }
  }
  std::vector<cv::Rect> out;
  for (std::size_t i = 0; i < boxes.size(); ++i)
    if (areas[i] >= min_area_px) out.push_back(boxes[i]);
  return out;
}
}  // namespace

cv::Mat TargetDetector::selective_foreground(const cv::Mat& frame_bgr) {
  cv::Mat frame_f;
  frame_bgr.convertTo(frame_f, CV_32FC3);
  if (background_.empty() || background_.size() != frame_bgr.size()) {
    background_ = frame_f.clone();
    return cv::Mat::zeros(frame_bgr.size(), CV_8U);
  }
  cv::Mat diff;
  cv::absdiff(frame_f, background_, diff);
  std::vector<cv::Mat> ch;
  cv::split(diff, ch);
  cv::Mat dmax = cv::max(cv::max(ch[0], ch[1]), ch[2]);
  // Robust noise level of the largest-channel difference (most pixels are background).
  std::vector<float> sample;
  sample.reserve(dmax.total() / 16 + 1);
  for (int y = 0; y < dmax.rows; y += 4) {
    const float* row = dmax.ptr<float>(y);
    for (int x = 0; x < dmax.cols; x += 4) sample.push_back(row[x]);
  }
  auto mid = sample.begin() + static_cast<std::ptrdiff_t>(sample.size() / 2);
  std::nth_element(sample.begin(), mid, sample.end());
  // The median of the largest of three |N(0, s)| is about 1.3 s.
  const double sigma = *mid / 1.3;
  const double threshold = std::max(params_.fg_min_dn, params_.fg_sigma * sigma);
  fg_threshold_ = threshold;
  cv::Mat fg = dmax > threshold;

  // Learn everywhere during warm-up; afterwards confirmed tracks are protected.
  const double rate = frames_ < params_.warmup_frames ? 1.0 / (frames_ + 2.0) : params_.bg_rate;
  cv::Mat protect = cv::Mat::zeros(frame_bgr.size(), CV_8U);
  const cv::Rect image_rect(0, 0, frame_bgr.cols, frame_bgr.rows);
  if (frames_ >= params_.warmup_frames) {
    for (const Track& t : tracks_) {
      if (!t.confirmed || t.missed_frames > 2) continue;
      const int m = 4;
      protect(cv::Rect(t.box.x - m, t.box.y - m, t.box.width + 2 * m, t.box.height + 2 * m) &
              image_rect)
          .setTo(255);
    }
  }
  cv::Mat updated;
  cv::addWeighted(background_, 1.0 - rate, frame_f, rate, 0.0, updated);
  if (frames_ >= params_.warmup_frames && cv::countNonZero(fg) > 0) {
    cv::Mat slow_fg = fg;
    if (params_.slow_fg_only_near_tracks) {
      cv::Mat near = cv::Mat::zeros(frame_bgr.size(), CV_8U);
      const int m = 4;
      for (const Track& t : tracks_)
        near(cv::Rect(t.box.x - m, t.box.y - m, t.box.width + 2 * m, t.box.height + 2 * m) &
             image_rect)
            .setTo(255);
      slow_fg = fg & near;
    }
    cv::Mat fg_rate;
    cv::addWeighted(background_, 1.0 - params_.bg_rate_foreground, frame_f,
                    params_.bg_rate_foreground, 0.0, fg_rate);
    fg_rate.copyTo(updated, slow_fg);
  }
  if (cv::countNonZero(protect) > 0) {
    cv::Mat slow;
    cv::addWeighted(background_, 1.0 - params_.bg_rate_tracked, frame_f, params_.bg_rate_tracked,
                    0.0, slow);
    slow.copyTo(updated, protect);
  }
  background_ = updated;
  return fg;
}

void TargetDetector::clear_vacated(const cv::Mat& frame_bgr) {
  const cv::Rect image_rect(0, 0, frame_bgr.cols, frame_bgr.rows);
  cv::Mat bg8;
  bool have_bg8 = false;
  for (Track& t : tracks_) {
    const cv::Rect a = t.stand_box & image_rect;
    if (a.width < 4 || a.height < 8) {
      t.stand_box = cv::Rect();
      continue;
    }
    // The stand box only matters while the person is leaving it: once their track is centred
    // outside it, or their ghost there is gone, forget it (else a person who later stands
    // there again would have their own pixels taken for a ghost).
    const double cx = t.box.x + 0.5 * t.box.width;
    const bool fg_here = cv::countNonZero(foreground_(a) > 200) > 0;
    if (cx < a.x || cx > a.x + a.width || (!t.appearance && !fg_here)) {
      t.stand_box = cv::Rect();
      continue;
    }
    if (!fg_here) continue;  // still standing
    if (!have_bg8) {
      background_.convertTo(bg8, CV_8UC3);
      have_bg8 = true;
    }
    // Where is the person the background learnt inside the stand box now?
    const int r = params_.vacated_search_px;
    const cv::Rect w = cv::Rect(a.x - r, a.y - 2, a.width + 2 * r, a.height + 4) & image_rect;
    if (w.width < a.width || w.height < a.height) continue;
    cv::Mat res;
    cv::matchTemplate(frame_bgr(w), bg8(a), res, cv::TM_SQDIFF);
    cv::Point loc;
    cv::minMaxLoc(res, nullptr, nullptr, &loc, nullptr);
    const cv::Point d(w.x + loc.x - a.x, w.y + loc.y - a.y);
    if (std::abs(d.x) < 1 && std::abs(d.y) < 1) continue;  // not moved (yet)
    if (std::abs(d.x) > a.width + 2) {
      t.stand_box = cv::Rect();  // gone from it; what is left is a separate ghost blob
      continue;
    }
    const float thr = static_cast<float>(fg_threshold_);
    auto close = [thr](const cv::Vec3b& u, const cv::Vec3b& v) {
      for (int c = 0; c < 3; ++c)
        if (std::abs(static_cast<int>(u[c]) - static_cast<int>(v[c])) > thr) return false;
      return true;
    };
    for (int y = a.y; y < a.y + a.height; ++y) {
      for (int x = a.x; x < a.x + a.width; ++x) {
        if (foreground_.at<uchar>(y, x) <= 200) continue;
        const cv::Vec3b now = frame_bgr.at<cv::Vec3b>(y, x);
        // The person shown here now came from (x, y) - d of their learnt picture.
        const cv::Point from(x - d.x, y - d.y);
        if (a.contains(from) && close(now, bg8.at<cv::Vec3b>(from))) continue;
        // The learnt picture here is now shown at (x, y) + d: the person has left this pixel.
        const cv::Point to(x + d.x, y + d.y);
        if (!image_rect.contains(to) ||
            !close(bg8.at<cv::Vec3b>(y, x), frame_bgr.at<cv::Vec3b>(to)))
          continue;
        const cv::Vec3b& f = now;
        background_.at<cv::Vec3f>(y, x) = cv::Vec3f(f[0], f[1], f[2]);
        foreground_.at<uchar>(y, x) = 0;
      }
    }
  }
}

void TargetDetector::drop_ghosts(const cv::Mat& frame_bgr, const cv::Mat& fg) {
  // A ghost (where something stood while the background was learnt) has its outline in the
  // background model, not in the frame; a real target has it in the frame.
  cv::Mat grey_now, grey_bg, bg8;
  cv::cvtColor(frame_bgr, grey_now, cv::COLOR_BGR2GRAY);
  background_.convertTo(bg8, CV_8UC3);
  cv::cvtColor(bg8, grey_bg, cv::COLOR_BGR2GRAY);
  const cv::Mat k3 = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  std::vector<cv::Rect> kept;
  for (const cv::Rect& box : detections_) {
    const cv::Rect roi = cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) &
                         cv::Rect(0, 0, frame_bgr.cols, frame_bgr.rows);
    cv::Mat m = fg(roi), eroded;
    cv::erode(m, eroded, k3);
    const cv::Mat outline = m & ~eroded;
    auto edge = [&](const cv::Mat& grey) {
      cv::Mat gx, gy, mag;
      cv::Sobel(grey(roi), gx, CV_32F, 1, 0);
      cv::Sobel(grey(roi), gy, CV_32F, 0, 1);
      cv::magnitude(gx, gy, mag);
      return cv::mean(mag, outline)[0];
    };
    const double now = edge(grey_now), before = edge(grey_bg);
    if (before > params_.ghost_edge_ratio * now) {
      cv::Mat f;
      frame_bgr(roi).convertTo(f, CV_32FC3);
      f.copyTo(background_(roi), m);  // forget the ghost at once
      foreground_(roi).setTo(0, m);
      continue;
    }
    kept.push_back(box);
  }
  detections_ = std::move(kept);
}

TargetDetector::TargetDetector(const TargetParams& params) : params_(params) {
  reset();
}

TargetDetector::~TargetDetector() = default;

void TargetDetector::reset() {
  mog_ = cv::createBackgroundSubtractorMOG2(params_.history, params_.var_threshold, true);
  background_.release();
  if (params_.use_hog && !hog_) {
    hog_ = std::make_unique<cv::HOGDescriptor>();
    hog_->setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
  }
  if (params_.use_appearance && !people_) {
    people_ = std::make_unique<cv::HOGDescriptor>(cv::Size(48, 96), cv::Size(16, 16),
                                                  cv::Size(8, 8), cv::Size(8, 8), 9);
    people_->setSVMDetector(cv::HOGDescriptor::getDaimlerPeopleDetector());
  }
  tracks_.clear();
  detections_.clear();
  foreground_.release();
  recent_.clear();
  frames_ = 0;
}

std::vector<cv::Rect> TargetDetector::appearance_people(const cv::Mat& frame_bgr) const {
  cv::Mat up;
  const double s = std::max(1.0, params_.appearance_upscale);
  if (s > 1.0)
    cv::resize(frame_bgr, up, cv::Size(), s, s, cv::INTER_LINEAR);
  else
    up = frame_bgr;
  std::vector<cv::Rect> found;
  std::vector<double> weights;
  people_->detectMultiScale(up, found, weights, 0.0, cv::Size(8, 8), cv::Size(0, 0), 1.05, 2.0);
  std::vector<cv::Rect> out;
  for (std::size_t i = 0; i < found.size(); ++i) {
    if (i >= weights.size() || weights[i] < params_.appearance_threshold) continue;
    // The Daimler training windows hold the person in their middle 3/4 of the height (12 px of
    // margin above and below in 96); pedestrians are about 0.37 times as wide as tall.
    const double wx = found[i].x / s, wy = found[i].y / s;
    const double ww = found[i].width / s, wh = found[i].height / s;
    const double h = 0.74 * wh, w = 0.37 * h;
    out.emplace_back(static_cast<int>(std::lround(wx + 0.5 * ww - 0.5 * w)),
                     static_cast<int>(std::lround(wy + 0.125 * wh)),
                     static_cast<int>(std::lround(w)), static_cast<int>(std::lround(h)));
  }
  return out;
}

std::vector<cv::Rect> TargetDetector::motion_boxes(const cv::Mat& frame_bgr,
                                                   const std::vector<cv::Rect>& predicted) {
  std::vector<cv::Rect> out(tracks_.size());
  const int lag = std::max(1, params_.motion_lag_frames);
  const bool have_old = static_cast<int>(recent_.size()) >= lag &&
                        recent_.front().size() == frame_bgr.size() &&
                        params_.background == BackgroundKind::selective;
  const cv::Rect image_rect(0, 0, frame_bgr.cols, frame_bgr.rows);
  for (std::size_t i = 0; have_old && i < tracks_.size(); ++i) {
    const Track& t = tracks_[i];
    if (!t.confirmed || t.missed_frames > 2) continue;
    const cv::Point2d& v = t.velocity_px_per_frame;
    const int m = params_.motion_margin_px +
                  static_cast<int>(std::ceil(2.0 * std::max(std::abs(v.x), std::abs(v.y))));
    const cv::Rect& p = predicted[i];
    const cv::Rect region =
        cv::Rect(p.x - m, p.y - m, p.width + 2 * m, p.height + 2 * m) & image_rect;
    if (region.width < 3 || region.height < 3) continue;
    cv::Mat diff;
    cv::absdiff(frame_bgr(region), recent_.front()(region), diff);
    std::vector<cv::Mat> ch;
    cv::split(diff, ch);
    const cv::Mat moved = cv::max(cv::max(ch[0], ch[1]), ch[2]) > fg_threshold_;
    // Camera noise gives isolated pixels; an outline that moved is a line: keep pixels with at
    // least two moving neighbours.
    cv::Mat ones, count;
    moved.convertTo(ones, CV_8U, 1.0 / 255.0);
    cv::boxFilter(ones, count, CV_8U, cv::Size(3, 3), cv::Point(-1, -1), false);
    const cv::Mat kept = moved & (count >= 3);
    if (cv::countNonZero(kept) < params_.motion_min_px_per_row * p.height) continue;
    // A walking person's outline moves over their whole height; a standing one who only moves
    // a part (turns, sways) keeps their blob.
    const cv::Rect bb = cv::boundingRect(kept) + region.tl();
    if (bb.height < params_.motion_min_height_ratio * p.height) continue;
    out[i] = bb;
  }
  recent_.push_back(frame_bgr.clone());
  while (static_cast<int>(recent_.size()) > lag) recent_.erase(recent_.begin());
  return out;
}

std::vector<Track> TargetDetector::update(const cv::Mat& frame_bgr) {
  CV_Assert(frame_bgr.type() == CV_8UC3);
  if (params_.background == BackgroundKind::mog2)
    mog_->apply(frame_bgr, foreground_, params_.learning_rate);
  else
    foreground_ = selective_foreground(frame_bgr);
  ++frames_;
  detections_.clear();
  // Each track's box predicted with constant velocity.
  std::vector<cv::Rect> predicted;
  for (const Track& t : tracks_) {
    cv::Rect p = t.box;
    p.x += static_cast<int>(std::lround(t.velocity_px_per_frame.x));
    p.y += static_cast<int>(std::lround(t.velocity_px_per_frame.y));
    predicted.push_back(p);
  }
  const std::vector<cv::Rect> moving = params_.use_motion_extent
                                           ? motion_boxes(frame_bgr, predicted)
                                           : std::vector<cv::Rect>(tracks_.size());
  if (frames_ > params_.warmup_frames) {
    if (params_.background == BackgroundKind::selective) {
      // Ghost test on the separate foreground components, before nearby ones are merged: a
      // person who walks away from where they stood during warm-up leaves a ghost right beside
      // them, and merged with it their box is twice as wide. drop_ghosts learns the ghosts into
      // the background and clears them from the foreground. Where a tracked person is moving
      // now (their motion box) nothing is a ghost.
      if (params_.clear_vacated) clear_vacated(frame_bgr);
      cv::Mat fg_test = foreground_ > 200;
      for (const cv::Rect& b : moving)
        if (!b.empty()) fg_test(b).setTo(0);
      detections_ = blobs_with_closing(fg_test, std::max(4, params_.min_area_px / 4), 0, 0);
      if (!detections_.empty()) drop_ghosts(frame_bgr, fg_test);
    }
    detections_ = foreground_blobs(foreground_, params_.min_area_px, params_.merge_gap_px);
  }
  // Appearance detections for people nobody has seen move (none overlapping a motion blob).
  std::vector<bool> from_appearance(detections_.size(), false);
  const bool moving_confirmed = std::any_of(
      tracks_.begin(), tracks_.end(), [&](const Track& t) { return t.confirmed && !t.appearance; });
  if (people_ && frames_ > params_.warmup_frames && !moving_confirmed &&
      frames_ % std::max(1, params_.appearance_every) == 0) {
    for (const cv::Rect& b : appearance_people(frame_bgr)) {
      const bool near_motion = std::any_of(detections_.begin(), detections_.end(),
                                           [&](const cv::Rect& d) { return !(d & b).empty(); });
      if (near_motion) continue;
      detections_.push_back(b);
      from_appearance.push_back(true);
    }
  }

  // Greedy association: best IoU pairs first, against each track's predicted box.
  struct Pair {
    double iou;
    std::size_t t, d;
  };
  std::vector<Pair> pairs;
  for (std::size_t t = 0; t < tracks_.size(); ++t)
    for (std::size_t d = 0; d < detections_.size(); ++d) {
      const double iou = box_iou(predicted[t], detections_[d]);
      if (iou >= params_.match_iou) pairs.push_back({iou, t, d});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.iou > b.iou; });
  std::vector<bool> track_used(tracks_.size(), false), det_used(detections_.size(), false);
  const double a = params_.box_smoothing;
  auto measure = [&](std::size_t ti, const cv::Rect& d, bool appearance_cue) {
    track_used[ti] = true;
    Track& t = tracks_[ti];
    const cv::Point2d old_c(t.box.x + 0.5 * t.box.width, t.box.y + 0.5 * t.box.height);
    auto mix = [a](double pred, double meas) {
      return static_cast<int>(std::lround((1.0 - a) * pred + a * meas));
    };
    const cv::Rect& pr = predicted[ti];
    t.box =
        cv::Rect(mix(pr.x, d.x), mix(pr.y, d.y), mix(pr.width, d.width), mix(pr.height, d.height));
    const cv::Point2d new_c(t.box.x + 0.5 * t.box.width, t.box.y + 0.5 * t.box.height);
    t.velocity_px_per_frame = 0.5 * t.velocity_px_per_frame + 0.5 * (new_c - old_c);
    t.max_displacement_px = std::max(t.max_displacement_px, cv::norm(new_c - t.birth_centre));
    ++t.hits;
    t.missed_frames = 0;
    // A person first found by their look who now moves is tracked by motion from here on.
    if (!appearance_cue && t.max_displacement_px >= params_.confirm_motion_px) t.appearance = false;
  };
  for (const Pair& p : pairs) {
    if (track_used[p.t] || det_used[p.d]) continue;
    det_used[p.d] = true;
    // A moving person's extent comes from what moved (their blob may hold their ghost).
    const bool by_motion = !moving[p.t].empty();
    measure(p.t, by_motion ? moving[p.t] : detections_[p.d], !by_motion && from_appearance[p.d]);
  }
  // A moving person whose foreground blob was lost (the background holds their picture).
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    if (!track_used[i] && !moving[i].empty()) measure(i, moving[i], false);
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    if (track_used[i]) continue;
    ++tracks_[i].missed_frames;
    tracks_[i].box = predicted[i];
    tracks_[i].velocity_px_per_frame *= params_.coast_velocity_decay;
  }
  std::erase_if(tracks_, [&](const Track& t) { return t.missed_frames > params_.max_missed; });
  for (std::size_t d = 0; d < detections_.size(); ++d) {
    if (det_used[d]) continue;
    Track t;
    t.id = next_id_++;
    t.box = detections_[d];
    t.birth_centre = cv::Point2d(t.box.x + 0.5 * t.box.width, t.box.y + 0.5 * t.box.height);
    t.hits = 1;
    t.appearance = from_appearance[d];
    if (t.appearance) {
      const int m = params_.stand_margin_px;
      t.stand_box = cv::Rect(t.box.x - m, t.box.y - m, t.box.width + 2 * m, t.box.height + 2 * m) &
                    cv::Rect(0, 0, frame_bgr.cols, frame_bgr.rows);
    }
    tracks_.push_back(t);
  }

  const cv::Rect image_rect(0, 0, frame_bgr.cols, frame_bgr.rows);
  std::vector<Track> out;
  for (Track& t : tracks_) {
    t.box &= image_rect;
    const double aspect = t.box.width > 0 ? static_cast<double>(t.box.height) / t.box.width : 0.0;
    t.kind = aspect >= params_.person_min_aspect ? TargetKind::person
             : aspect > 0.0 && aspect < 0.9      ? TargetKind::vehicle
                                                 : TargetKind::other;
    // Motion tracks must also have moved (ghosts never move); appearance tracks are people by
    // their look, standing still included.
    if (t.hits >= params_.confirm_hits &&
        (t.appearance || t.max_displacement_px >= params_.confirm_motion_px))
      t.confirmed = true;
    if (hog_ && t.kind == TargetKind::person && !t.hog_confirmed && t.missed_frames == 0) {
      // HOG wants at least its 64x128 window: look at the box with a margin, upscaled if small.
      const cv::Rect roi = cv::Rect(t.box.x - t.box.width / 2, t.box.y - t.box.height / 8,
                                    2 * t.box.width, t.box.height + t.box.height / 4) &
                           image_rect;
      if (!roi.empty()) {
        cv::Mat patch = frame_bgr(roi);
        const double scale = std::max(1.0, 144.0 / roi.height);
        if (scale > 1.0) cv::resize(patch, patch, cv::Size(), scale, scale, cv::INTER_LINEAR);
        if (patch.cols >= 64 && patch.rows >= 128) {
          std::vector<cv::Rect> found;
          hog_->detectMultiScale(patch, found, 0.0, cv::Size(8, 8), cv::Size(0, 0), 1.1, 2.0);
          t.hog_confirmed = !found.empty();
        }
      }
    }
    if (t.confirmed && frames_ > params_.warmup_frames) out.push_back(t);
  }
  return out;
}

}  // namespace ldv::vision
