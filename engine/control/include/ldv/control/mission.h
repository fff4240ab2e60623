#pragma once
// The automatic workflow (paper Sections II.B and V, Fig. 2, Table 4) as one synchronous function:
//   1. detect a person in the PTZ feed (camera still, wide zoom);
//   2. centre and zoom on them, segment the view and rank the surfaces near them;
//   3-5. hypothesis and test, for each candidate: point the laser there, triangulate the distance
//        (with its eq. 9 error bar), focus, read the level several times with small spot moves
//        (speckle fading), and record;
//   6. go back to the best candidate and listen; while listening, follow the person and re-select
//      when they move too far from the chosen surface.
// The beam never crosses the person: their box (with a margin) is a keep-out zone of the safety
// interlock for every PTU move, and while candidates are tested and while listening the still
// view is watched for anyone walking towards the beam (BeamWatch). The laser is lit only where
// something needs it: in the spot searches' laser-on frames, from the end of a candidate's
// pointing to the end of its reads, and while listening; it is dark during the pointing's moves,
// between candidates and while a new view is segmented. Only device calls are used (no
// simulator truth); device time is spent through the devices and the shared clock, so a headless
// mission in fast time measures the real sequence's duration.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

#include "ldv/control/beam_watch.h"
#include "ldv/control/commands.h"
#include "ldv/control/engine.h"
#include "ldv/control/interlock.h"
#include "ldv/control/pointing.h"
#include "ldv/devices/device_set.h"
#include "ldv/devices/velocity_source.h"
#include "ldv/geometry/rig_calibration.h"

namespace ldv::control {

struct MissionOptions {
  FocusStrategy focus = FocusStrategy::fast;
  PointingMethod pointing = PointingMethod::model;
  double duration_s = 30.0;          // device time from the start, listening included
  double detect_timeout_s = 20.0;    // give up when no person shows in this long
  int max_candidates = 4;            // surfaces tested per selection
  int level_reads = 3;               // reads per candidate, at different spots of it
  int level_sweep_counts = 2;        // PTU counts the spot sweeps sideways during those reads
  double person_view_heights = 2.5;  // the zoomed view is this many person heights tall
  // The zoomed view is widened until the beam's path to the person images inside it from this
  // range on (m; 0: not widened), so the watch sees anybody walking into it there. Nearer than
  // this is the rig's own space, where nobody is expected to walk (keep it clear). The mirror
  // sits a metre from the camera, so for a person beyond 10 m this is the widest zoom or nearly
  // (the wide watch; use_zoomed_watch for the view zoomed on the person alone).
  double watch_beam_from_m = 3.5;
  double reselect_person_heights = 1.5;  // re-select when the person is this far from the surface
  double pointing_accept_px = 3.0;       // a non-converged pointing this close still gets measured
  // Device time a candidate's pointing may spend in spot searches that find nothing before it
  // gives the candidate up (a spot the camera cannot see would otherwise be looked for five
  // times, 2.4 s each; a search that finds nothing takes 0.1-2.4 s).
  double candidate_search_budget_s = 3.0;
  // How long the return to the chosen surface waits for somebody in the way to walk on before
  // the next best surface is taken instead.
  double return_wait_s = 1.5;
  double near_m = 2.0, far_m = 200.0;
  double ptu_speed_rad_s = 1.0;  // the PTU's top speed is 60 deg/s
  double listen_block_s = 0.1;   // velocity read size while listening
  double max_listen_s = 1e9;     // stop after listening this long (benchmarks)
  // Hypothesis-and-test shortcuts (ours; both off gives the paper's sequence of exact pointing
  // and full focus at every candidate): stop pointing at the first spot on the candidate's
  // region, and leave a candidate as soon as its focus search shows it cannot beat the best so far.
  bool measure_anywhere_on_surface = true;
  bool bound_by_best_so_far = true;
  // The operator's no-go zones: the interlock keeps the beam out of them for the whole mission.
  std::vector<KeepOutZone> no_go_zones;
  // Watching the still view for people walking into the beam path while candidates are tested
  // and while listening; head room above changes no person zone explains (a head the colour of
  // the wall behind it); people found standing in one view kept out for 4 s after it.
  BeamWatchParams watch{.head_fraction = 0.3, .standing_hold_s = 4.0};
  // The watch also keeps out of where the zoomed view's reference differs from the detector's
  // background (empty_view.h): people who stood still since before it, whom no change shows.
  bool watch_standing = true;
  // And out of where the reference shows a head (vision::skin_heads): somebody who stood still
  // since before the detector's first frame, whom neither a change nor the empty view shows.
  bool watch_heads = true;
};

// The zoomed watch (ldv-bench safety and mission --zoomed-watch; the default until session 13):
// the view zoomed on the person only, without head room. Measured (docs/BENCHMARKS.md, safety):
// it measures more candidates per selection (2.85 of 4 against 1.95), as the interlock does not
// see the beam's path beside and below the person; but crossers walk into the beam unseen where
// it images outside that view (seeds 1-40: 12 events in 2 missions against none with the wide
// watch), so it is not the default.
void use_zoomed_watch(MissionOptions& options);

struct MissionCandidate {
  std::string label;  // "L1", "L2", ... in ranking order (Table 4's names)
  Eigen::Vector2d aim_px{0, 0};
  double rank_score = 0;
  int camera_zoom = 0;
  double camera_pan_rad = 0, camera_tilt_rad = 0;
  bool pointed = false;  // the spot reached the surface (converged or close)
  double pointing_error_px = -1;
  int pointing_iterations = 0;
  geom::PanTilt ptu;  // where the PTU was when the level was read
  std::optional<double> distance_m, distance_error_m;
  std::optional<int> focus_step;
  std::vector<int> level_reads;
  double mean_level = 0;
  double pointing_time_s = 0, focus_time_s = 0, read_time_s = 0, time_spent_s = 0;
  std::string note;  // why it was not measured, or the focus path
};

struct MissionStep {
  std::string name;  // "detect", "zoom", "segment", "L1", ..., "return", "listen"
  double start_s = 0, end_s = 0;
};

struct MissionSelection {
  double started_s = 0;     // device time the selection began (person detected / re-select)
  double listening_s = -1;  // device time listening began on the chosen surface (-1: never)
  std::vector<MissionCandidate> candidates;
  int chosen = -1;  // index into candidates
  Eigen::Vector2d person_centre_px{0, 0};
  double person_height_px = 0;
};

struct MissionReport {
  Status status;                             // ok, cancelled, or what stopped the mission
  double start_s = 0, end_s = 0;             // device time
  double first_detection_s = -1;             // device time a person was first confirmed
  std::vector<MissionSelection> selections;  // the first, then each re-selection
  std::vector<MissionStep> steps;
  int refused_moves = 0;  // PTU moves the interlock refused (the beam would cross the person)
  // Device faults (device_guard.h): failed calls, retries, calls recovered by a retry, calls
  // given up on, and restarts of the mission after a device did not come back in time.
  long device_failures = 0, device_retries = 0, device_recovered = 0, device_gave_up = 0;
  int restarts = 0;
  std::string focus_strategy, pointing_method;
  // Device time from first detection to listening on the first chosen surface (-1: never).
  double detection_to_listening_s() const;
};

// What the caller sees while the mission runs (the engine publishes snapshots from it; the CLI
// feeds velocity blocks to the voice pipeline).
struct MissionHooks {
  std::function<void(const std::string& phase)> on_phase;
  std::function<void(const cv::Mat& frame_bgr)> on_frame;
  std::function<void(const MissionSelection&)> on_selection;
  std::function<void(const VelocityBlock&)> on_velocity;  // only while listening
  // Right after a candidate's level reads, the PTU back on its spot and the focus where it was
  // found (benchmarks read the simulator's truth here).
  std::function<void(std::size_t selection, const MissionCandidate&)> on_measured;
  std::function<void(const std::string& level, const std::string& text)> on_log;
  // Overlays for a live view (the engine's snapshots), in the current camera image: the person
  // tracks after each detector update, the segmentation's regions of the zoomed view (empty when
  // the view changes), and the laser spot each pointing ended on.
  std::function<void(const std::vector<Track>&)> on_tracks;
  std::function<void(const std::vector<Region>&)> on_regions;
  std::function<void(const Eigen::Vector2d& spot_px)> on_spot;
};

MissionReport run_mission(const DeviceSet& devices, const geom::RigCalibration& calibration,
                          const MissionOptions& options, const MissionHooks& hooks = {},
                          std::stop_token stop = {});

}  // namespace ldv::control
