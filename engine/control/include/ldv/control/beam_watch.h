#pragma once
// Watching the still camera view while the beam stands or steps between candidates (issue #10).
//
// The interlock keeps the beam out of the zones it knows, but between two person detections
// people walk: the followed person towards a candidate surface, somebody else across the beam
// path. While the camera stands still, anything that moved since the laser-off reference frame
// shows up as a changed region of the frame; each one becomes a keep-out zone until the next
// look, and the laser goes off the moment the resting beam crosses one. A look costs one camera
// frame, so looks are paced (`period_s` of device time) rather than made before every command.
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "ldv/control/interlock.h"
#include "ldv/control/pointing.h"
#include "ldv/devices/device_set.h"

namespace ldv::control {

struct BeamWatchParams {
  int changed_grey_levels = 30;  // per channel; the simulated sensor noise is a few levels
  int min_area_px = 400;         // smaller changes: noise, or the laser spot and its speckle
  // Walking room until the next look: a person at 2 m/s covers 0.4 m in a period of 0.15 s plus
  // the frame it waits for, a quarter of a 1.7 m person's image height. People walk on the
  // floor: the room is sideways (in image x); up and down the zone grows only by its outline.
  double margin_fraction = 0.25;
  // Above a changed region no person zone explains, this fraction of its height is kept out too
  // (a head that did not change against the background). A region whose top lies in the zone of a
  // detected person is that person, whose head the detector's box holds: the surfaces just above
  // the followed person are the likeliest candidates.
  double head_fraction = 0.0;
  double period_s = 0.15;  // device time between looks
  // The longest focus move made without a look: longer ones are split, since a move blocks the
  // caller until the lens arrives (ldv-bench safety, seed 70 before session 15: a 946-step move
  // to a candidate's predicted step left the lit beam 0.37 s without a look, and the followed
  // person, hidden behind the lab's checkerboard, came into it; the simulated person
  // walked through the board, but somebody stepping out from behind an occluder meets the same
  // gap). The OFV-505's motor covers 500 steps in about 0.13 s; each split costs a command round
  // trip and a settle.
  int focus_steps_per_look = 500;
  // The tallest person the far bound allows for (m), with the box error: a changed region of
  // image height h lies nearer than tallest_m * f / h (part of a person is no taller than all).
  double tallest_m = 2.3;
  // The watch sees only its view: a resting beam whose stretch from the farther of
  // view_near_fraction of the followed person's nearest range (the fixed zones' range bounds)
  // and view_from_m, out to the farther of their farthest range and view_to_m, images outside
  // it, `view_margin_px` in from the border, is unwatched, and the laser stays off there
  // (ldv-bench safety, seed 19: the first move to a candidate left the beam outside the zoomed
  // view, the spot searches kept the laser on there for seconds, and a crosser at 8 m, in front
  // of the person at 20 m, walked into it unseen). The beam's first metres stay outside the view
  // whatever is done: nobody there can be seen. Off unless required: on seeds 1-20 of ldv-bench
  // safety the stretch from half the person's nearest range removed seed 19's two events but
  // halved the missions that reached listening (12 -> 6 of 20; the refused spot searches end
  // candidates). From 3.5 m (the rig's own space, MissionOptions::watch_beam_from_m) to 8 m,
  // on seeds 1-80 after the lab's crossers came into the lab (`ldv-bench safety
  // --beam-in-view-from 3.5`), it left 4 events of 13 but 17 missions of 39 listening.
  bool require_beam_in_view = false;
  double view_near_fraction = 0.5;
  double view_from_m = 0.0;
  double view_to_m = 0.0;
  double view_margin_px = 2.0;
  // A spot search whose beam images outside the view somewhere from unseen_from_m out to the
  // range the spot is expected at flashes once (one laser-on frame, not the long alternation for
  // faint far spots), and when that flash shows no spot the beam may be on somebody the watch
  // cannot see: for unseen_miss_hold_s of device time after it no spot search along a partly
  // unseen path is made (ldv-bench safety, lab seed 150: a crosser standing just outside the
  // wide view's left border, where the beams to the candidates left of the followed person
  // passed 4.3 m out, took 51 flashes of one candidate's spot searches). 0: off (the mission sets
  // it to MissionOptions::watch_beam_from_m; nearer is the rig's own space).
  double unseen_from_m = 0.0;
  double unseen_miss_hold_s = 10.0;
  // The zones of people found standing in a view (add_standing, add_heads) hold on for this long
  // after the next start: somebody standing in the new reference shows no change against it,
  // and the new view may not show them standing out either (ldv-bench safety, lab seed 22: a
  // crosser whose head was found in one view, still standing 1 s later in the next, where the
  // head was cut by the top border, took a flash there). 0: only until the next start.
  double standing_hold_s = 0.0;
};

// Bounding boxes of the regions of `frame_bgr` that differ from `reference_bgr` (same still
// view) in more than min_area_px pixels after a 3x3 opening.
std::vector<cv::Rect> changed_regions(const cv::Mat& reference_bgr, const cv::Mat& frame_bgr,
                                      const BeamWatchParams& params = {});

// The keep-out zone for a changed region seen in `camera`: the box with its walking margin, from
// the camera out to the range a person this tall in the image can be at. With `head_room`, also
// head_fraction of its height above it: what changed of a person may be their clothes only, a
// head and hair the colour of the wall behind staying out of the region (ldv-bench safety, seed
// 25: a crosser 4.5 m from the rig was seen from the chest down, and the beam, imaged 35 px above
// the region, hit their head). A region cut by the image's left or right border keeps out
// everything beyond that border and above it (the rest of somebody there is out of view).
KeepOutZone zone_for_changed_region(const cv::Rect& box, const CameraPose& camera,
                                    const BeamWatchParams& params = {}, bool head_room = false);

// The keep-out zone for a head seen in `camera` (vision::skin_heads): the person it belongs to
// stands below it, so the zone goes from just above the head down the height of a person, as
// wide as their shoulders and walking room, and out to the farthest range a head this wide in
// the image can be at (the blob may be part of a face; the whole head is wider still, so nearer).
KeepOutZone zone_for_head(const cv::Rect& head, const CameraPose& camera,
                          const BeamWatchParams& params = {});

class BeamWatch {
 public:
  // `devices` are the ones the watch grabs frames from and switches the laser with; `interlock`
  // is the one every PTU move of the caller goes through.
  BeamWatch(const DeviceSet& devices, SafetyInterlock& interlock, BeamWatchParams params = {});

  // Watches the view `camera` from its laser-off `reference_bgr`. `fixed` are the zones that hold
  // whatever is seen (the followed person where they were detected).
  void start(const cv::Mat& reference_bgr, const CameraPose& camera,
             std::vector<KeepOutZone> fixed);
  void stop() { active_ = false; }
  bool active() const { return active_; }

  // Where the beam stands (the last PTU pose the caller moved to), so a look needs no PTU query.
  void set_beam(geom::PanTilt ptu) { beam_ = ptu; }
  void forget_beam() { beam_.reset(); }
  // The range (along the beam) where the caller expects the next spot (PointingPlant's).
  void expect_spot_at_range(double range_m) { expected_range_m_ = range_m; }
  // Whether the beam where the caller last moved it images outside the view anywhere from
  // unseen_from_m out to the expected range (false when off, inactive or nothing is known).
  bool beam_partly_unseen() const;
  // A flash along a partly unseen path showed no spot now; and whether one did within
  // unseen_miss_hold_s.
  void note_unseen_miss();
  bool unseen_miss_held() const;
  // Zones from elsewhere that hold until replaced (the people a tracker follows while listening).
  void set_tracked(std::vector<KeepOutZone> zones) { tracked_ = std::move(zones); }
  // Regions of this view where people already stood when the reference was taken (found against
  // an empty view of the scene, empty_view.h): a change against the reference cannot show them.
  // Each becomes a zone like a changed region's, held until the next start (and standing_hold_s
  // after it), and the interlock gets them at once.
  void add_standing(const std::vector<cv::Rect>& regions);
  // Heads seen in this view (vision::skin_heads): people standing there whatever the reference
  // holds. Each one that no standing region and no detected person's zone already holds becomes
  // zone_for_head, held until the next start, and the interlock gets them.
  void add_heads(const std::vector<cv::Rect>& heads);

  // Looks again when `period_s` has passed since the last look (grabbing a frame).
  void tick();
  // Looks at a frame the caller grabbed of the same view.
  void look(const cv::Mat& frame_bgr);

  // Whether the last look found the resting beam crossing a zone or out of view (and switched
  // the laser off).
  bool beam_blocked() const { return blocked_; }
  // Whether the beam where the caller last moved it is outside what the watch sees (no frame
  // needed); when it is, the laser goes off and the watch counts as blocked until a look finds
  // the beam clear and in view.
  bool hold_if_unwatched();
  int looks() const { return looks_; }
  const BeamWatchParams& params() const { return p_; }

 private:
  DeviceSet d_;
  SafetyInterlock& interlock_;
  BeamWatchParams p_;
  bool active_ = false, blocked_ = false, in_tick_ = false;
  cv::Mat reference_;
  CameraPose camera_;
  std::vector<KeepOutZone> fixed_, tracked_, standing_;
  // Standing zones of earlier views, each with the device time it holds until.
  std::vector<std::pair<KeepOutZone, double>> earlier_standing_;
  // The zone for a region of this view that changed or stands out: walking room, head room
  // unless a person zone explains it, and that person's near bound when one holds it.
  KeepOutZone zone_for(const cv::Rect& region) const;
  std::vector<KeepOutZone> held_zones() const;  // fixed, tracked and standing
  // Whether the top of a changed region lies in a zone of a detected person drawn in this view.
  bool explained(const cv::Rect& region) const;
  // The zone of a detected person, drawn in this view with a near bound, that holds all of a
  // changed region: that person moving, at the range the zone bounds (a change reaching out of
  // it may be somebody nearer).
  const KeepOutZone* holding_zone(const cv::Rect& region) const;
  bool unwatched(geom::PanTilt at) const;

  std::optional<geom::PanTilt> beam_;
  std::optional<std::pair<double, double>> view_range_m_;  // from the fixed zones
  double last_look_s_ = -1e300;
  int looks_ = 0;
  std::optional<double> expected_range_m_;
  std::optional<double> unseen_miss_s_;
};

// A pointing plant that lets the watch look before each PTU move and each spot search, and tells
// it where the beam went.
class WatchedPlant final : public PointingPlant {
 public:
  WatchedPlant(PointingPlant& inner, BeamWatch& watch) : inner_(inner), watch_(watch) {}
  Status move_ptu(geom::PanTilt target, std::stop_token stop) override;
  Result<geom::PanTilt> ptu_position() override { return inner_.ptu_position(); }
  geom::PanTilt ptu_resolution() const override { return inner_.ptu_resolution(); }
  Result<Eigen::Vector2d> find_spot(const geom::EpipolarSegment& search,
                                    std::stop_token stop) override;
  void expect_spot_at_range(double range_m) override {
    watch_.expect_spot_at_range(range_m);
    inner_.expect_spot_at_range(range_m);
  }

 private:
  PointingPlant& inner_;
  BeamWatch& watch_;
};

// A vibrometer that lets the watch look before each focus move and level read, for the focus
// searches, which stand the beam still for half a second or more. Moves longer than
// focus_steps_per_look go in pieces with a look between them; the vibrometer keeps the step it
// last set or read so that a split needs no query (one is made when it does not know).
class WatchedVibrometer final : public Vibrometer {
 public:
  WatchedVibrometer(Vibrometer& inner, BeamWatch& watch) : inner_(inner), watch_(watch) {}
  std::string name() const override { return inner_.name(); }
  Result<FocusRange> focus_range() override { return inner_.focus_range(); }
  Result<int> focus_step() override;
  Status set_focus_step(int step) override;
  Status start_autofocus(AutofocusSpan span) override;
  Status start_autofocus_area(int min_step, int max_step) override;
  Result<AutofocusStatus> autofocus_status() override;
  Result<int> signal_level() override;
  Result<int> signal_level_full_scale() override { return inner_.signal_level_full_scale(); }
  Status set_laser(bool on) override;  // refused on while the watch holds the laser off
  Result<bool> laser_on() override { return inner_.laser_on(); }
  Status set_velocity_range(double mm_s_per_v) override {
    return inner_.set_velocity_range(mm_s_per_v);
  }
  Result<double> velocity_range() override { return inner_.velocity_range(); }
  std::uint64_t commands_sent() const override { return inner_.commands_sent(); }

 private:
  Vibrometer& inner_;
  BeamWatch& watch_;
  std::optional<int> step_;  // where the lens is, when known
};

// A clock whose sleeps let the watch look every period (the focus's wait for a device sweep).
class WatchedClock final : public Clock {
 public:
  WatchedClock(Clock& inner, BeamWatch& watch) : inner_(inner), watch_(watch) {}
  double now_s() const override { return inner_.now_s(); }
  bool sleep_until(double t_s, std::stop_token stop = {}) override;
  bool is_fast() const override { return inner_.is_fast(); }

 private:
  Clock& inner_;
  BeamWatch& watch_;
};

}  // namespace ldv::control
