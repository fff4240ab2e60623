// The calibration wizard's device work on the engine thread (see engine_wizard.h).
#include "ldv/control/engine_wizard.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <opencv2/imgproc.hpp>

#include "ldv/calib/calibration_file.h"
#include "ldv/calib/intrinsics.h"
#include "ldv/geometry/pointing.h"

namespace ldv::control {
namespace {

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// The PTU as the wizard's procedures see it: every absolute or relative move goes through the
// engine's interlocked move (host.move_ptu: checked slew, straight path, blanking), so the calib
// layer's point_at_click and spot grid cannot put the beam into a person or a no-go zone.
class InterlockedPtu final : public PanTiltUnit {
 public:
  InterlockedPtu(std::shared_ptr<PanTiltUnit> inner, const EngineWizardHost& host,
                 const std::stop_token& stop)
      : inner_(std::move(inner)), host_(host), stop_(stop) {}
  std::string name() const override { return inner_->name(); }
  Result<PtuLimits> limits() override { return inner_->limits(); }
  Status move_to(double pan_rad, double tilt_rad) override {
    if (!host_.move_ptu) return {StatusCode::not_supported, "no interlocked PTU move"};
    return host_.move_ptu({pan_rad, tilt_rad}, stop_);
  }
  Status move_by(double delta_pan_rad, double delta_tilt_rad) override {
    const auto at = inner_->position();
    if (!at) return at.status();
    return move_to(at->pan_rad + delta_pan_rad, at->tilt_rad + delta_tilt_rad);
  }
  Status set_speed(double pan_rad_s, double tilt_rad_s) override {
    return inner_->set_speed(pan_rad_s, tilt_rad_s);
  }
  Status await_motion(double timeout_s) override { return inner_->await_motion(timeout_s); }
  Status halt() override { return inner_->halt(); }
  Result<geom::PanTilt> position() override { return inner_->position(); }

 private:
  std::shared_ptr<PanTiltUnit> inner_;
  const EngineWizardHost& host_;
  const std::stop_token& stop_;
};

using calib::board_hull;

// "the simulator" -> "The simulator" at the start of a sentence.
std::string capitalised(std::string s) {
  if (!s.empty() && s[0] >= 'a' && s[0] <= 'z') s[0] = static_cast<char>(s[0] - 'a' + 'A');
  return s;
}

int& count_for(std::vector<std::pair<int, int>>& counts, int zoom) {
  for (auto& [z, n] : counts)
    if (z == zoom) return n;
  counts.emplace_back(zoom, 0);
  return counts.back().second;
}

}  // namespace

EngineWizard::EngineWizard(EngineWizardHost host, std::shared_ptr<WizardSetup> setup)
    : host_(std::move(host)), setup_(std::move(setup)), guarded_(host_.devices) {
  if (guarded_.ptu) guarded_.ptu = std::make_shared<InterlockedPtu>(guarded_.ptu, host_, stop_);
  refresh();
}

void EngineWizard::note(const std::string& text) {
  if (host_.log) host_.log("info", "calibration: " + text);
}

void EngineWizard::error(const std::string& text) {
  last_error_ = text;
  if (host_.log) host_.log("warn", "calibration: " + text);
  refresh();
}

void EngineWizard::progress(const std::string& text) {
  work_note_ = text;
  refresh();
  if (host_.publish) host_.publish();
}

void EngineWizard::refresh() {
  if (!host_.view) return;
  WizardView& v = *host_.view;
  if (!wizard_) {
    v = WizardView{};
    v.last_error = last_error_;
    return;
  }
  const calib::WizardStatus s = wizard_->status();
  v.active = true;
  v.step = s.step_name;
  v.progress = s.progress;
  v.residuals = s.residuals;
  v.last_error = last_error_;
  if (!work_note_.empty()) {
    v.instruction = work_note_;
    return;
  }
  v.instruction = assist_note_ + s.instruction;
  const bool hands = setup_ && setup_->assist;
  switch (s.step) {
    case calib::WizardStep::intrinsics:
    case calib::WizardStep::extrinsics:
      if (hands) v.instruction += " (Accept: " + setup_->assist_name + " places the board.)";
      break;
    case calib::WizardStep::focus_curve:
      v.instruction +=
          hands ? " Click the target on the live view, or Accept: " + setup_->assist_name +
                      " aims the camera at the next target."
                : " Click the target on the live view.";
      break;
    case calib::WizardStep::validation:
      v.instruction += hands ? " Click points on the live view, or Accept: " + setup_->assist_name +
                                   " aims at the whiteboard and clicks a grid."
                             : " Click points on the live view.";
      break;
    default: break;
  }
}

calib::WizardConfig EngineWizard::default_config() const {
  calib::WizardConfig c;
  const geom::RigCalibration& cal = host_.calibration();
  for (const auto& e : cal.intrinsics.entries()) c.zooms.push_back(e.zoom_position);
  if (c.zooms.empty()) c.zooms = {0};
  if (!cal.intrinsics.empty()) {
    const geom::Intrinsics& k = cal.intrinsics.entries().front().intrinsics;
    c.image_size = cv::Size(k.width_px, k.height_px);
  }
  c.prior.design = cal.extrinsics;  // the rig the engine runs on, as the design
  c.prior.lens_to_mirror_m = calib::lens_to_mirror_at_home_m(cal.extrinsics);
  c.ptu_resolution_rad = cal.ptu_resolution_rad;
  return c;
}

Result<calib::CameraAim> EngineWizard::camera_now() {
  if (!guarded_.camera) return Status(StatusCode::disconnected, "no camera");
  const auto p = guarded_.camera->position();
  if (!p) return p.status();
  return calib::CameraAim{p->pan_rad, p->tilt_rad, p->zoom_position};
}

int EngineWizard::next_intrinsics_zoom() const {
  // The zoom with the fewest views (the first such in the wizard's order).
  int best = options_.wizard.zooms.front(), fewest = 1 << 30;
  for (int z : options_.wizard.zooms) {
    int n = 0;
    for (const auto& [zoom, count] : views_added_)
      if (zoom == z) n = count;
    if (n < fewest) best = z, fewest = n;
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
void EngineWizard::execute(const Wizard& c, std::stop_token stop) {
  stop_ = stop;
  last_error_.clear();
  assist_note_.clear();
  work_note_.clear();
  using A = WizardAction;
  if (c.action == A::start) {
    start();
  } else if (c.action == A::load) {
    load(c.path);
  } else if (!wizard_) {
    error("the calibration wizard is not running: press Start");
  } else {
    switch (c.action) {
      case A::accept: accept(stop); break;
      case A::next: next(); break;
      case A::back: back(); break;
      case A::save: save(c.path); break;
      case A::abort: abort(); break;
      default: break;
    }
  }
  work_note_.clear();
  refresh();
  stop_ = {};
}

void EngineWizard::start() {
  if (setup_) {
    options_ = setup_->procedure;
  } else {
    options_ = calib::ProcedureOptions{};
    options_.wizard = default_config();
  }
  if (options_.wizard.zooms.empty()) options_.wizard.zooms = default_config().zooms;
  const bool restart = wizard_.has_value();
  wizard_.emplace(options_.wizard);
  view_attempts_.clear();
  views_added_.clear();
  boards_tried_ = focus_tried_ = 0;
  board_hull_.reset();
  last_range_m_.reset();
  ptu_offset_sum_.setZero();
  ptu_offset_n_ = 0;
  std::string zooms;
  for (int z : options_.wizard.zooms) zooms += (zooms.empty() ? "" : ", ") + std::to_string(z);
  note(std::string(restart ? "wizard restarted" : "wizard started") + " (zooms " + zooms +
       (setup_ && setup_->assist ? "; " + setup_->assist_name + " holds the board" : "") + ")");
}

void EngineWizard::abort() {
  wizard_.reset();
  board_hull_.reset();
  if (setup_ && setup_->assist) setup_->assist->remove_board();
  note("wizard aborted; the engine keeps its calibration");
}

void EngineWizard::accept(std::stop_token stop) {
  if (!guarded_.camera || !guarded_.ptu || !guarded_.ldv || !guarded_.clock)
    return error("the wizard needs camera, PTU, LDV and clock");
  switch (wizard_->step()) {
    case calib::WizardStep::intrinsics: return accept_intrinsics();
    case calib::WizardStep::extrinsics: return accept_extrinsics(stop);
    case calib::WizardStep::focus_curve: return accept_focus(stop);
    case calib::WizardStep::validation: return accept_validation(stop);
    case calib::WizardStep::save: return error("nothing to capture: press Save with a file name");
    case calib::WizardStep::done: return error("the wizard has finished");
  }
}

void EngineWizard::accept_intrinsics() {
  const calib::BoardSpec& board = options_.wizard.board;
  if (setup_ && setup_->assist) {
    const int zoom = next_intrinsics_zoom();
    int& tried = count_for(view_attempts_, zoom);
    const int index = tried++;
    const auto aim =
        setup_->assist->place_board_for_intrinsics(zoom, index, options_.views_per_zoom);
    if (!aim)
      return error(setup_->assist_name + " cannot place the board at zoom " + std::to_string(zoom));
    if (Status s = calib::aim_camera(guarded_, *aim); !s.ok())
      return error("intrinsics: camera: " + s.to_string());
    assist_note_ = capitalised(setup_->assist_name) + " placed the board (zoom " +
                   std::to_string(zoom) + ", pose " + std::to_string(index + 1) +
                   ") for the last Accept. Next: ";
  }
  const auto cam = camera_now();
  if (!cam) return error("intrinsics: camera: " + cam.status().to_string());
  const auto& zooms = options_.wizard.zooms;
  if (std::find(zooms.begin(), zooms.end(), cam->zoom_position) == zooms.end())
    return error("the camera is at zoom " + std::to_string(cam->zoom_position) +
                 ", not one of the wizard's zooms: set zoom " +
                 std::to_string(next_intrinsics_zoom()));
  // The laser off for the capture so that its spot cannot disturb the corners.
  const auto laser = guarded_.ldv->laser_on();
  if (laser && *laser) (void)guarded_.ldv->set_laser(false);
  auto frame = guarded_.camera->grab();
  if (laser && *laser) (void)guarded_.ldv->set_laser(true);
  if (!frame) return error("intrinsics: camera: " + frame.status().to_string());
  const calib::BoardDetection det = calib::detect_board(frame->image_bgr, board);
  if (!det.found)
    return error("no checkerboard (" + std::to_string(board.inner_cols) + "x" +
                 std::to_string(board.inner_rows) + " inner corners) in the frame at zoom " +
                 std::to_string(cam->zoom_position) + ": hold the whole board in view");
  if (Status s = wizard_->add_board_view(cam->zoom_position, det.corners_px); !s.ok())
    return error("intrinsics: " + s.message());
  const int n = ++count_for(views_added_, cam->zoom_position);
  note("intrinsics: view " + std::to_string(n) + " at zoom " + std::to_string(cam->zoom_position));
}

void EngineWizard::accept_extrinsics(std::stop_token stop) {
  const calib::BoardSpec& board = options_.wizard.board;
  std::vector<int> zooms;
  for (const auto& e : wizard_->calibration().intrinsics.entries())
    zooms.push_back(e.zoom_position);
  if (setup_ && setup_->assist) {
    const int index = boards_tried_++;
    const auto aim = setup_->assist->place_board_for_extrinsics(index, options_.boards, zooms);
    if (!aim) return error(setup_->assist_name + " cannot place another board");
    if (Status s = calib::aim_camera(guarded_, *aim); !s.ok())
      return error("extrinsics: camera: " + s.to_string());
    assist_note_ = capitalised(setup_->assist_name) + " placed board " + std::to_string(index + 1) +
                   " for the last Accept. Next: ";
  }
  Status s = guarded_.ldv->set_laser(false);
  if (!s.ok()) return error("extrinsics: laser: " + s.to_string());
  auto frame = guarded_.camera->grab();
  if (s = guarded_.ldv->set_laser(true); !s.ok())
    return error("extrinsics: laser: " + s.to_string());
  if (!frame) return error("extrinsics: camera: " + frame.status().to_string());
  const calib::BoardDetection det = calib::detect_board(frame->image_bgr, board);
  if (!det.found)
    return error("no checkerboard in the frame: place the board 3-8 m away in the laser's reach");
  const auto cam = camera_now();
  if (!cam) return error("extrinsics: camera: " + cam.status().to_string());
  const auto pose =
      wizard_->set_board(det.corners_px, cam->zoom_position, cam->pan_rad, cam->tilt_rad);
  if (!pose) return error("extrinsics: " + pose.status().message());
  board_hull_ = board_hull(det.corners_px, board);
  const std::size_t before = wizard_->spots().size();
  refused_moves_ = 0;
  s = spot_grid(frame->image_bgr, *cam, pose->camera_from_board, stop);
  const std::size_t added = wizard_->spots().size() - before;
  if (!s.ok())
    return error("extrinsics: board " + std::to_string(wizard_->boards().size()) + ": " +
                 s.message() + " after " + std::to_string(added) + " spots");
  note("extrinsics: board " + std::to_string(wizard_->boards().size()) + ": " +
       std::to_string(added) + " spots on it, " + std::to_string(wizard_->spots().size()) +
       " in all" +
       (refused_moves_
            ? "; " + std::to_string(refused_moves_) + " PTU moves refused (interlock or limits)"
            : std::string()));
}

Status EngineWizard::spot_grid(const cv::Mat& frame, const calib::CameraAim& cam,
                               const geom::Rigid3& camera_from_board, std::stop_token stop) {
  const calib::BoardSpec& board = options_.wizard.board;
  const geom::RigExtrinsics rig = wizard_->calibration().extrinsics;  // the design until solved
  const geom::Rigid3 ldv_from_cam = geom::ldv_from_camera(rig, cam.pan_rad, cam.tilt_rad);
  if (Status s = calib::focus_on_board(*guarded_.ldv, wizard_->calibration(), cam,
                                       camera_from_board, board);
      !s.ok())
    return s;
  const geom::Intrinsics k = wizard_->calibration().intrinsics.at(cam.zoom_position);
  const std::vector<Eigen::Vector3d> targets = calib::dark_square_targets(
      board, camera_from_board, k, frame,
      static_cast<std::size_t>(options_.spots_per_side * options_.spots_per_side));
  geom::PanTilt hint;
  int found = 0, tried = 0;
  const int board_no = static_cast<int>(wizard_->boards().size());
  for (const Eigen::Vector3d& p_cam : targets) {
    if (stop.stop_requested()) return Status(StatusCode::cancelled, "sweep cancelled");
    ++tried;
    progress("Board " + std::to_string(board_no) + ": laser spot " + std::to_string(tried) +
             " of " + std::to_string(targets.size()) + " (" + std::to_string(found) +
             " on the board so far); Cancel stops the sweep and keeps the spots.");
    const auto beam = geom::point_beam_at(rig, ldv_from_cam * p_cam, hint);
    if (!beam) continue;
    hint = beam->ptu;
    // The design rig misses by a few mrad; the offset learnt from the spots found so far (actual
    // PTU angles minus the design's angles for where the spot landed) corrects it.
    const Eigen::Vector2d off =
        ptu_offset_n_ ? Eigen::Vector2d(ptu_offset_sum_ / ptu_offset_n_) : Eigen::Vector2d::Zero();
    Status s = calib::move_ptu(guarded_, beam->ptu.pan_rad + off.x(), beam->ptu.tilt_rad + off.y());
    if (s.code() == StatusCode::cancelled) return s;
    if (!s.ok()) {  // outside the limits or refused by the interlock: skip this spot
      ++refused_moves_;
      continue;
    }
    const auto ptu = guarded_.ptu->position();
    if (!ptu) return ptu.status();
    vision::SpotSearchRegion region;
    const auto predicted = ptu_offset_n_ ? geom::project(k, p_cam)
                                         : wizard_->predicted_spot_px(ptu->pan_rad, ptu->tilt_rad);
    if (predicted) {
      region.seed = *predicted;
      region.seed_radius_px = options_.spot_search_radius_px;
    }
    const auto m = calib::measure_spot(guarded_, region, options_.spot);
    if (!m) continue;
    const cv::Point2f px(static_cast<float>(m->pixel.x()), static_cast<float>(m->pixel.y()));
    if (cv::pointPolygonTest(*board_hull_, px, false) <= 0) continue;  // off the board
    if (!wizard_->add_spot(m->ptu_pan_rad, m->ptu_tilt_rad, m->pixel).ok()) continue;
    ++found;
    if (const auto landed = calib::spot_point_in_camera(wizard_->spots().back())) {
      if (const auto back = geom::point_beam_at(rig, ldv_from_cam * *landed, hint)) {
        ptu_offset_sum_ += Eigen::Vector2d(m->ptu_pan_rad - back->ptu.pan_rad,
                                           m->ptu_tilt_rad - back->ptu.tilt_rad);
        ++ptu_offset_n_;
      }
    }
  }
  work_note_.clear();
  return {};
}

Status EngineWizard::spot_near(const Eigen::Vector2d& seed_px, double radius_px) {
  vision::SpotSearchRegion region;
  region.seed = seed_px;
  region.seed_radius_px = radius_px;
  const auto m = calib::measure_spot(guarded_, region, options_.spot);
  if (!m) return m.status();
  const cv::Point2f px(static_cast<float>(m->pixel.x()), static_cast<float>(m->pixel.y()));
  if (cv::pointPolygonTest(*board_hull_, px, false) <= 0)
    return Status(
        StatusCode::invalid_argument,
        "the spot at " + fmt("(%.1f, %.1f)", m->pixel.x(), m->pixel.y()) + " is not on the board");
  return wizard_->add_spot(m->ptu_pan_rad, m->ptu_tilt_rad, m->pixel);
}

void EngineWizard::accept_focus(std::stop_token stop) {
  if (!(setup_ && setup_->assist))
    return error("click a retro-reflective target on the live view (calibration click mode)");
  std::vector<int> zooms;
  for (const auto& e : wizard_->calibration().intrinsics.entries())
    zooms.push_back(e.zoom_position);
  const int index = focus_tried_++;
  const auto click = setup_->assist->focus_target(index, options_.focus_targets, zooms);
  if (!click) return error(setup_->assist_name + " has no further retro-reflective target");
  assist_note_ = capitalised(setup_->assist_name) + " aimed the camera at target " +
                 std::to_string(index + 1) + " and clicked it for the last Accept. Next: ";
  if (Status s = focus_at(*click, stop); !s.ok()) return error("focus curve: " + s.message());
}

void EngineWizard::accept_validation(std::stop_token stop) {
  if (!(setup_ && setup_->assist))
    return error("click points on a flat wall on the live view (calibration click mode)");
  std::vector<int> zooms;
  for (const auto& e : wizard_->calibration().intrinsics.entries())
    zooms.push_back(e.zoom_position);
  const std::vector<calib::TargetClick> clicks = setup_->assist->plane_clicks(zooms);
  if (clicks.empty()) return error(setup_->assist_name + " finds no flat wall to click");
  assist_note_ =
      capitalised(setup_->assist_name) +
      " aimed the camera at the whiteboard and clicked a grid for the last Accept. Next: ";
  int ok = 0, failed = 0;
  std::string why;
  for (std::size_t i = 0; i < clicks.size(); ++i) {
    if (stop.stop_requested())
      return error("validation: cancelled after " + std::to_string(ok) + " points");
    progress("Plane point " + std::to_string(i + 1) + " of " + std::to_string(clicks.size()) +
             "; Cancel stops and keeps the points.");
    Status s = plane_point_at(clicks[i], stop);
    if (s.ok()) {
      ++ok;
    } else {
      ++failed;
      why = s.message();
    }
  }
  note("validation: " + std::to_string(ok) + " plane points, " + std::to_string(failed) +
       " clicks missed" + (why.empty() ? "" : " (last: " + why + ")"));
}

Result<calib::PointedSpot> EngineWizard::point_at(calib::TargetClick click, double tolerance_px,
                                                  std::stop_token stop) {
  // A click carries no range. point_at_click starts at a guessed range and finds the spot at the
  // widest zoom first, but a far spot is too faint there and a wrong guess then puts the beam out
  // of the click's narrow view; so the guesses are tried in turn: the last pointed range (clicks
  // on the same wall or nearby targets), the assist's or the setup's guess, then 25, 60, 120 m.
  std::vector<double> guesses;
  if (last_range_m_) guesses.push_back(*last_range_m_);
  guesses.push_back(click.distance_guess_m);
  for (double g : {25.0, 60.0, 120.0}) guesses.push_back(g);
  std::vector<double> tried;
  Status last(StatusCode::device_error, "no range guess");
  for (double g : guesses) {
    if (std::any_of(tried.begin(), tried.end(),
                    [g](double t) { return std::abs(std::log(g / t)) < 0.2; }))
      continue;
    tried.push_back(g);
    click.distance_guess_m = g;
    auto p = calib::point_at_click(guarded_, wizard_->calibration(), click, tolerance_px,
                                   options_.spot, stop);
    if (p) {
      last_range_m_ = p->triangulation.distance_m;
      return p;
    }
    last = p.status();
    if (last.code() == StatusCode::cancelled || stop.stop_requested()) break;
  }
  return last;
}

Status EngineWizard::focus_at(const calib::TargetClick& click, std::stop_token stop) {
  const auto p = point_at(click, 6.0, stop);
  if (!p) return p.status();
  Vibrometer& ldv = *guarded_.ldv;
  if (Status s = ldv.start_autofocus(AutofocusSpan::full); !s.ok()) return s;
  AutofocusState state = AutofocusState::searching;
  for (int poll = 0; poll < 400 && state == AutofocusState::searching; ++poll) {
    if (!guarded_.clock->sleep_for(0.1, stop) || stop.stop_requested())
      return Status(StatusCode::cancelled, "autofocus wait cancelled");
    const auto st = ldv.autofocus_status();
    if (!st) return st.status();
    state = st->state;
    if (poll % 5 == 0)
      progress("The device's autofocus at " + fmt("%.1f m", p->triangulation.distance_m) + ": " +
               fmt("%.0f %%", 100.0 * st->progress));
  }
  work_note_.clear();
  if (state != AutofocusState::found)
    return Status(StatusCode::device_error, "the autofocus did not find a peak");
  const auto step = ldv.focus_step();
  if (!step) return step.status();
  const double dist = p->triangulation.distance_m;
  if (Status s = wizard_->add_focus_sample(dist, *step); !s.ok()) return s;
  note(fmt("focus curve: %.2f m -> step %.0f (spot %.2f px from the click)", dist, *step,
           p->click_error_px));
  return {};
}

Status EngineWizard::plane_point_at(const calib::TargetClick& click, std::stop_token stop) {
  // The plane experiment needs points on the wall, not exactly at the clicks: 4 px will do.
  const auto p = point_at(click, 4.0, stop);
  if (!p) return p.status();
  return wizard_->add_plane_point(p->triangulation.point_in_ldv);
}

void EngineWizard::pick(const WizardPick& c, std::stop_token stop) {
  stop_ = stop;
  last_error_.clear();
  assist_note_.clear();
  work_note_.clear();
  [&] {
    if (!wizard_) return error("calibration click ignored: the wizard is not running");
    if (!std::isfinite(c.x_px) || !std::isfinite(c.y_px))
      return error("calibration click: not a pixel");
    const auto cam = camera_now();
    if (!cam) return error("calibration click: camera: " + cam.status().to_string());
    cv::Size size = options_.wizard.image_size;
    if (!wizard_->calibration().intrinsics.empty()) {
      const geom::Intrinsics k = wizard_->calibration().intrinsics.at(cam->zoom_position);
      size = cv::Size(k.width_px, k.height_px);
    }
    if (c.x_px < 0 || c.y_px < 0 || c.x_px > size.width - 1 || c.y_px > size.height - 1)
      return error("calibration click " + fmt("(%.1f, %.1f)", c.x_px, c.y_px) +
                   " is outside the image (" + std::to_string(size.width) + "x" +
                   std::to_string(size.height) + ")");
    wizard_->pick(c.x_px, c.y_px);
    calib::TargetClick click;
    click.camera = *cam;
    click.pixel = Eigen::Vector2d(c.x_px, c.y_px);
    click.distance_guess_m = setup_ ? setup_->click_range_guess_m : 10.0;
    switch (wizard_->step()) {
      case calib::WizardStep::intrinsics:
        return error("the intrinsics step takes no clicks: hold the board in view and Accept");
      case calib::WizardStep::extrinsics: {
        if (!board_hull_) return error("Accept a board placement before clicking its spots");
        (void)wizard_->take_seed();
        if (Status s = spot_near(click.pixel, 40.0); !s.ok())
          return error("extrinsics click: " + s.message());
        return note("extrinsics: spot added at the click");
      }
      case calib::WizardStep::focus_curve:
        if (Status s = focus_at(click, stop); !s.ok()) return error("focus curve: " + s.message());
        return;
      case calib::WizardStep::validation:
        if (Status s = plane_point_at(click, stop); !s.ok())
          return error("validation: " + s.message());
        return;
      default: return error("this step takes no clicks");
    }
  }();
  work_note_.clear();
  refresh();
  stop_ = {};
}

void EngineWizard::next() {
  const calib::WizardStep from = wizard_->step();
  if (from == calib::WizardStep::extrinsics)
    progress("Solving the extrinsics (four-step baseline, then the joint solve)...");
  work_note_.clear();
  if (Status s = wizard_->next(); !s.ok()) return error(s.message());
  board_hull_.reset();
  if ((from == calib::WizardStep::intrinsics || from == calib::WizardStep::extrinsics) && setup_ &&
      setup_->assist)
    setup_->assist->remove_board();
  note(wizard_->status().summary);
}

void EngineWizard::back() {
  if (Status s = wizard_->back(); !s.ok()) return error(s.message());
  board_hull_.reset();
  note(std::string("back to the ") + calib::to_string(wizard_->step()) + " step");
}

void EngineWizard::save(const std::string& path) {
  if (path.empty()) return error("Save: give a file name");
  calib::CalibrationMetadata meta;
  if (guarded_.camera) meta.camera_name = guarded_.camera->name();
  if (guarded_.ptu) meta.ptu_name = guarded_.ptu->name();
  if (guarded_.ldv) meta.ldv_name = guarded_.ldv->name();
  meta.created_utc = utc_now();
  if (Status s = wizard_->save(path, meta); !s.ok()) return error("Save: " + s.message());
  note("written to " + path + " (Load it to use it)");
}

void EngineWizard::load(const std::string& path) {
  if (path.empty()) return error("Load: give a file name");
  const std::string keeps =
      " The engine keeps its calibration (" + host_.calibration().source + ").";
  calib::CalibrationMetadata meta;
  auto loaded = calib::load_calibration(path, &meta);
  if (!loaded) return error("Load: " + loaded.status().message() + "." + keeps);
  // The image size and the focus range must be these devices'; names only warn (the same rig
  // behind emulators or real drivers reports other names).
  calib::DeviceExpectations expect;
  if (host_.devices.camera) {
    if (auto f = host_.devices.camera->grab(); f) {
      expect.image_width_px = f->image_bgr.cols;
      expect.image_height_px = f->image_bgr.rows;
    }
  }
  if (host_.devices.ldv) {
    if (auto r = host_.devices.ldv->focus_range(); r) {
      expect.focus_min_step = r->min_step;
      expect.focus_max_step = r->max_step;
    }
  }
  if (Status s = calib::check_calibration_matches(*loaded, meta, expect); !s.ok())
    return error("Load: " + path + ": " + s.message() + "." + keeps);
  if (host_.devices.camera && !meta.camera_name.empty() &&
      meta.camera_name != host_.devices.camera->name() && host_.log)
    host_.log("warn", "calibration: " + path + " was made with camera '" + meta.camera_name +
                          "', this one is '" + host_.devices.camera->name() + "'");
  if (loaded->source.empty()) loaded->source = path;
  if (host_.use_calibration) host_.use_calibration(*loaded);
  note("the engine now uses " + path + " (" + loaded->source + ")");
}

}  // namespace ldv::control
