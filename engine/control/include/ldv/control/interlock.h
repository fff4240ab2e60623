#pragma once
// The laser-safety interlock: the engine refuses any PTU command whose beam would cross a
// person's region or an operator's no-go zone, at the destination or anywhere along the slew.
//
// Zones are image rectangles together with the camera pose (and intrinsics) they were drawn or
// detected in, so they stay valid when the camera turns. For a PTU pose the beam is the ray
// O'_L + t r; it is sampled from beam_near_m to beam_far_m (uniform in 1/t, like its image) and
// projected into each zone's camera; a zone is crossed when that polyline meets the rectangle
// inflated by margin_px. A person can only be hit by beam points in front of what is behind them,
// so a person zone may carry far_m (the background's range along the camera ray plus a margin);
// without it the whole beam is tested, which is the conservative choice.
// The slew is the straight line in PTU angles (move_ptu_safely sets the axis speeds in
// proportion so the device follows it), sampled finely enough that the beam's image moves less
// than margin_px between samples.
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

#include "ldv/control/commands.h"
#include "ldv/control/pointing.h"
#include "ldv/devices/pan_tilt_unit.h"
#include "ldv/devices/status.h"
#include "ldv/devices/vibrometer.h"
#include "ldv/geometry/rig.h"

namespace ldv::control {

struct KeepOutZone {
  PixelRect rect_px;  // in the image of `camera`
  CameraPose camera;  // pose and intrinsics when the zone was drawn or detected
  double far_m = std::numeric_limits<double>::infinity();  // range along the camera ray
  std::string label;                                       // "person 2", "no-go 1"
  double near_m = 0.0;  // beam points nearer than this (camera range) pass in front of the zone
};

struct InterlockOptions {
  double margin_px = 6.0;
  double beam_near_m = 0.5;
  double beam_far_m = 300.0;
  int beam_samples = 64;
  int max_slew_samples = 4000;
  // move_ptu_blanking makes every slew longer than this (PTU angle, either axis) with the laser
  // off, even when its path passes the zones: the zones hold only what a camera saw, and while
  // the camera is zoomed the beam's first metres lie outside its view (ldv-bench safety, seed 16:
  // a slew between two candidates swept the beam over the followed person 3 m from the rig, out
  // of the zoomed view). Blanking costs three LDV commands per slew: blanking every slew
  // (2 mrad) cost the mission bench 0.07-0.4 s per mission (5 seeds, median +0.4 s), 30 mrad
  // +0.03-0.07 s; the moves between candidates are longer than that, the pointing corrections
  // shorter. Negative: blank only slews whose path crosses a zone.
  double blank_slews_over_rad = 0.03;
};

class SafetyInterlock {
 public:
  explicit SafetyInterlock(geom::RigExtrinsics rig, InterlockOptions options = {});

  // A new calibration's rig (the wizard's Load); the zones stay.
  void set_rig(geom::RigExtrinsics rig);
  void add_no_go(KeepOutZone zone);
  void clear_no_go();
  // Replaces the person zones (the tracker's latest boxes).
  void set_persons(std::vector<KeepOutZone> persons);
  std::vector<KeepOutZone> no_go_zones() const;
  std::vector<KeepOutZone> person_zones() const;

  // ok, or out_of_range naming the zone the beam would cross.
  Status check_pose(geom::PanTilt ptu) const;
  Status check_slew(geom::PanTilt from, geom::PanTilt to) const;
  const InterlockOptions& options() const { return o_; }
  // Whether every point of the beam whose range from `camera` lies in [near_m, far_m] images
  // inside that camera's image, `margin_px` in from its border: what a watch of that view can see
  // walk into the beam. False when the beam misses the mirror or never reaches those ranges.
  bool beam_in_view(geom::PanTilt ptu, const CameraPose& camera, double near_m, double far_m,
                    double margin_px = 0.0) const;

 private:
  std::optional<std::string> crossed(geom::PanTilt ptu) const;
  double max_focal_px() const;

  geom::RigExtrinsics rig_;
  InterlockOptions o_;
  mutable std::mutex mutex_;
  std::vector<KeepOutZone> no_go_, persons_;
};

// Work for another device while the PTU travels (a PTU move is commanded, then awaited): run
// after the move has started and before waiting for its end, so its device time overlaps the slew.
using WhileMoving = std::function<void()>;

// The axis speeds a caller last set on its PTU (the device cannot be asked). With it a move of a
// few counts keeps the speeds it finds when they are fast enough instead of sending new ones: its
// path stays inside the small box between start and end, which is checked edge by edge instead.
struct PtuSpeeds {
  std::optional<geom::PanTilt> set_rad_s;
  std::optional<geom::PanTilt> resolution;  // one count per axis, read once from the device
};

// Checks the slew from the PTU's current position, sets the axis speeds in proportion (straight
// path in angle space), moves and waits for the end of the motion. Nothing moves when refused
// (and while_moving does not run).
Status move_ptu_safely(PanTiltUnit& ptu, const SafetyInterlock& interlock, geom::PanTilt target,
                       double speed_rad_s, std::stop_token stop = {},
                       const WhileMoving& while_moving = {}, PtuSpeeds* speeds = nullptr);

// The same, except that a slew across a zone to a safe destination, or any slew longer than
// InterlockOptions::blank_slews_over_rad, is made with the laser off (switched back on on
// arrival if it was on). A destination inside a zone is
// still refused.
Status move_ptu_blanking(PanTiltUnit& ptu, Vibrometer& ldv, const SafetyInterlock& interlock,
                         geom::PanTilt target, double speed_rad_s, std::stop_token stop = {},
                         const WhileMoving& while_moving = {}, PtuSpeeds* speeds = nullptr);

// For a beam standing still while the zones change (a person walks into it): when the laser is on
// and the beam where the PTU is now crosses a zone, the laser goes off at once. Returns ok when
// the beam is clear (laser untouched), out_of_range naming the zone when it switched the laser
// off (or found it off), or the device's error.
Status enforce_laser(PanTiltUnit& ptu, Vibrometer& ldv, const SafetyInterlock& interlock);

}  // namespace ldv::control
