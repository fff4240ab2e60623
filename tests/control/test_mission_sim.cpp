// The automatic mission on the simulated corridor: it reaches listening on a measured surface,
// the beam never lands on the person while it measures, triangulated distances agree with the
// truth within a few eq. 9 error bars, and the interlock refuses to put the beam on a person.
#if __has_include("ldv/sim/sim_devices.h") && __has_include("ldv/vision/targets.h")
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "ldv/control/engine.h"
#include "ldv/control/mission.h"
#include "ldv/control/person_view.h"
#include "ldv/geometry/pointing.h"
#include "ldv/geometry/triangulation.h"
#include "ldv/sim/render.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/sim_camera.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/sim_ldv.h"
#include "ldv/sim/truth.h"
#include "ldv/sim/world.h"
#include "ldv/vision/person_extent.h"
#include "ldv/vision/segmentation.h"

namespace ldv::control {
namespace {

struct Seen {
  std::string surface;
  bool person = false;
  double distance_m = 0;
};

TEST(MissionSim, ReachesListeningWithoutEverMeasuringOnThePerson) {
  std::shared_ptr<sim::World> world;
  auto clock = make_clock(true);
  DeviceSet d = sim::make_sim_devices_from_scene(sim::scene_path("corridor"), clock, 7, &world);
  ASSERT_TRUE(d.complete());
  const auto calib = sim::dev_calibration_from_scene(*world);
  MissionOptions o;
  o.duration_s = 30;
  o.max_listen_s = 0.3;
  std::vector<Seen> seen;
  std::vector<std::string> tested;  // first selection's labels, in the order they were tested
  MissionHooks hooks;
  hooks.on_measured = [&](std::size_t selection, const MissionCandidate& c) {
    if (selection == 0) tested.push_back(c.label);
    if (!c.pointed) return;
    const auto t = sim::ldv_truth(*d.ldv);
    ASSERT_TRUE(t.has_value());
    seen.push_back(
        {t->hit.surface ? t->hit.surface->name : "", t->hit.person_id >= 0, t->distance_m});
    if (c.distance_m && c.distance_error_m) {
      EXPECT_NEAR(*c.distance_m, t->distance_m, 4 * *c.distance_error_m + 0.05) << c.label;
    }
  };
  const MissionReport r = run_mission(d, calib, o, hooks);
  ASSERT_TRUE(r.status.ok()) << r.status.to_string();
  ASSERT_FALSE(r.selections.empty());
  const MissionSelection& s = r.selections.front();
  ASSERT_GE(s.chosen, 0);
  EXPECT_TRUE(s.candidates[std::size_t(s.chosen)].focus_step.has_value());
  EXPECT_GT(s.candidates[std::size_t(s.chosen)].mean_level, 5.0);
  EXPECT_GE(r.first_detection_s, 0.0);
  EXPECT_GT(r.detection_to_listening_s(), 0.0);
  EXPECT_FALSE(seen.empty());
  for (const Seen& x : seen) EXPECT_FALSE(x.person) << "a candidate was measured on the person";
  // The top-ranked candidate is tested first (its level bounds the others), each one once.
  ASSERT_EQ(tested.size(), s.candidates.size());
  EXPECT_EQ(tested.front(), "L1");
  for (const auto& c : s.candidates)
    EXPECT_EQ(std::count(tested.begin(), tested.end(), c.label), 1) << c.label;
  // Listening happens on the chosen surface: the PTU rests on its angles and the focus on its
  // step, whether the mission returned there or tested it last.
  const MissionSelection& last = r.selections.back();
  ASSERT_GE(last.chosen, 0);
  const MissionCandidate& chosen = last.candidates[std::size_t(last.chosen)];
  const auto at = d.ptu->position();
  ASSERT_TRUE(at.ok());
  EXPECT_NEAR(at->pan_rad, chosen.ptu.pan_rad, 1e-6);
  EXPECT_NEAR(at->tilt_rad, chosen.ptu.tilt_rad, 1e-6);
  EXPECT_EQ(d.ldv->focus_step().value_or(-1), chosen.focus_step.value_or(-2));
}

// The beam is lit only where something needs it: not while the new view is segmented (it
// still rests where the last selection left it), not between candidates (a refused move leaves
// it where the last one ended), and again on the chosen surface for listening.
TEST(MissionSim, TheLaserIsDarkBetweenCandidatesAndLitForListening) {
  std::shared_ptr<sim::World> world;
  auto clock = make_clock(true);
  DeviceSet d = sim::make_sim_devices_from_scene(sim::scene_path("corridor"), clock, 7, &world);
  ASSERT_TRUE(d.complete());
  const auto calib = sim::dev_calibration_from_scene(*world);
  MissionOptions o;
  o.duration_s = 12;
  o.max_listen_s = 0.3;
  int testing = 0, listening = 0;
  MissionHooks hooks;
  hooks.on_phase = [&](const std::string& phase) {
    const auto lit = d.ldv->laser_on();
    ASSERT_TRUE(lit.ok());
    if (phase.rfind("testing", 0) == 0) {
      ++testing;
      EXPECT_FALSE(*lit) << "lit at the start of " << phase;
    } else if (phase == "listening") {
      ++listening;
      EXPECT_TRUE(*lit) << "dark while listening";
    }
  };
  const MissionReport r = run_mission(d, calib, o, hooks);
  ASSERT_TRUE(r.status.ok()) << r.status.to_string();
  EXPECT_GE(testing, 2);
  EXPECT_GE(listening, 1);
}

// The simulated corridor's devices behind the mission's kind of plant, for the spot-search tests.
class MissionSimPlant : public ::testing::Test {
 protected:
  std::shared_ptr<sim::World> world;
  std::shared_ptr<Clock> clock = make_clock(true);
  DeviceSet d = sim::make_sim_devices_from_scene(sim::scene_path("corridor"), clock, 7, &world);
  const geom::RigCalibration calib = sim::dev_calibration_from_scene(*world);
  const SafetyInterlock interlock{calib.extrinsics};
  DevicePlant plant{d, interlock, 0.5, calib.focus};

  void SetUp() override { ASSERT_TRUE(d.complete()); }

  // Moves the beam through the middle pixel's ray 20 m out (it goes on to the corridor's end,
  // 28 m away, whose spot images on the segment) and returns the beam's image from 1 to 200 m.
  geom::EpipolarSegment aim_through_the_middle() {
    const auto cam = d.camera->position();
    EXPECT_TRUE(cam.ok());
    if (!cam) return {};
    const geom::Intrinsics& k = calib.intrinsics.at(cam->zoom_position);
    const geom::Ray3 middle = geom::camera_ray_in_ldv(calib.extrinsics, k, cam->pan_rad,
                                                      cam->tilt_rad, {k.cx_px, k.cy_px});
    const auto aim = geom::point_beam_at(calib.extrinsics, middle.origin + 20.0 * middle.direction);
    EXPECT_TRUE(aim.has_value());
    if (!aim) return {};
    EXPECT_TRUE(plant.move_ptu(aim->ptu, {}).ok());
    return geom::epipolar_segment(calib.extrinsics, k, cam->pan_rad, cam->tilt_rad,
                                  aim->ptu.pan_rad, aim->ptu.tilt_rad, 1.0, 200.0, 64);
  }
};

// A spot search leaves the laser as its caller asked: on (the operator's pointing ends on a lit
// spot) or off (the mission lights it once its pointing has converged), whether it found the spot
// or not.
TEST_F(MissionSimPlant, ASpotSearchLeavesTheLaserAsAsked) {
  const geom::EpipolarSegment along_beam = aim_through_the_middle();
  ASSERT_FALSE(along_beam.pixels.empty());
  int found = 0, missed = 0;
  for (const bool lit : {true, false}) {
    plant.set_lit_after_search(lit);
    // Focused for the spot's range, it is found; at the far end of the focus travel it is too
    // blurred to be.
    for (const bool focused : {true, false}) {
      if (focused)
        plant.expect_spot_at_range(27.0);
      else
        ASSERT_TRUE(d.ldv->set_focus_step(0).ok());
      ASSERT_TRUE(d.ldv->set_laser(!lit).ok());
      (plant.find_spot(along_beam, {}).ok() ? found : missed)++;
      EXPECT_EQ(d.ldv->laser_on().value_or(!lit), lit) << (lit ? "asked lit" : "asked dark");
    }
  }
  EXPECT_GT(found, 0);
  EXPECT_GT(missed, 0);
}

// A search that finds no spot alternates the laser on for up to 17 frames (faint far spots); asked
// for a single flash, it ends after its first laser-on frame.
TEST_F(MissionSimPlant, ASingleFlashSearchEndsAfterItsFirstLaserOnFrame) {
  const geom::EpipolarSegment along_beam = aim_through_the_middle();
  ASSERT_FALSE(along_beam.pixels.empty());
  plant.set_lit_after_search(false);
  // Defocused to the end of the travel, the spot is too blurred to be found.
  const auto commands_for_a_miss = [&](bool single) {
    plant.set_single_flash_check([single] { return single; });
    EXPECT_TRUE(d.ldv->set_focus_step(0).ok());
    const auto before = d.ldv->commands_sent();
    EXPECT_FALSE(plant.find_spot(along_beam, {}).ok());
    const auto sent = d.ldv->commands_sent() - before;
    EXPECT_FALSE(d.ldv->laser_on().value_or(true));
    return sent;
  };
  EXPECT_EQ(commands_for_a_miss(true), 3u);  // off, on, off
  EXPECT_GT(commands_for_a_miss(false), 20u);
}

// The check sees the laser-off frame before the first laser-on one; when it says somebody is at
// the beam, the search stops there, dark, and says so.
TEST_F(MissionSimPlant, ASpotSearchStopsDarkWhenItsDarkFrameCheckSaysSo) {
  plant.set_lit_after_search(false);
  ASSERT_TRUE(d.ldv->set_laser(false).ok());
  int checks = 0;
  bool lit_at_first_check = true;
  plant.set_dark_frame_check([&](const cv::Mat& frame) {
    if (checks++ == 0) lit_at_first_check = d.ldv->laser_on().value_or(true);
    EXPECT_FALSE(frame.empty());
    return false;
  });
  const auto commands = d.ldv->commands_sent();
  const auto spot =
      plant.find_spot({{Eigen::Vector2d(300, 200), Eigen::Vector2d(340, 200)}, {}}, {});
  const auto sent = d.ldv->commands_sent() - commands;
  EXPECT_EQ(spot.status().code(), StatusCode::out_of_range);
  EXPECT_EQ(checks, 1);
  EXPECT_FALSE(lit_at_first_check);
  EXPECT_FALSE(d.ldv->laser_on().value_or(true));
  // The laser-off command and the check's query: no laser-on command was sent.
  EXPECT_LE(sent, 2u);
}

// The wide watch widens the view until the beam's path from 3.5 m on images inside it: a crosser
// walking into the beam there is seen by the watch.
TEST(MissionSim, TheWideWatchSeesTheBeamFromThreeAndAHalfMetres) {
  const auto first_selection = [](bool wide) {
    std::shared_ptr<sim::World> world;
    auto clock = make_clock(true);
    DeviceSet d = sim::make_sim_devices_from_scene(sim::scene_path("corridor"), clock, 7, &world);
    MissionOptions o;
    o.duration_s = 12;
    o.max_listen_s = 0.3;
    if (!wide) use_zoomed_watch(o);
    const auto calib = sim::dev_calibration_from_scene(*world);
    const MissionReport r = run_mission(d, calib, o, {});
    EXPECT_TRUE(r.status.ok()) << r.status.to_string();
    return std::pair{r.selections.empty() ? MissionSelection{} : r.selections.front(), calib};
  };
  const auto [zoomed, calib] = first_selection(false);
  const auto [wide, calib_wide] = first_selection(true);
  ASSERT_FALSE(zoomed.candidates.empty());
  ASSERT_FALSE(wide.candidates.empty());
  EXPECT_LT(wide.candidates.front().camera_zoom, zoomed.candidates.front().camera_zoom);
  ASSERT_GE(wide.chosen, 0);
  const MissionCandidate& c = wide.candidates[std::size_t(wide.chosen)];
  ASSERT_TRUE(c.distance_m.has_value());
  CameraPose cam;
  cam.pan_rad = c.camera_pan_rad;
  cam.tilt_rad = c.camera_tilt_rad;
  cam.intrinsics = calib_wide.intrinsics.at(c.camera_zoom);
  const SafetyInterlock interlock(calib_wide.extrinsics);
  EXPECT_TRUE(interlock.beam_in_view(c.ptu, cam, 3.5, *c.distance_m, 0.0));
  // The zoomed view does not: the beam's first metres image beside it.
  ASSERT_GE(zoomed.chosen, 0);
  const MissionCandidate& z = zoomed.candidates[std::size_t(zoomed.chosen)];
  cam.pan_rad = z.camera_pan_rad;
  cam.tilt_rad = z.camera_tilt_rad;
  cam.intrinsics = calib.intrinsics.at(z.camera_zoom);
  EXPECT_FALSE(interlock.beam_in_view(z.ptu, cam, 3.5, z.distance_m.value_or(20.0), 0.0));
}

// The overlays the engine publishes come from the mission's hooks: person tracks that cover the
// person the simulator draws, the zoomed view's regions, and laser spots where the truth puts them.
TEST(MissionSim, OverlayHooksShowTracksRegionsAndSpotsWhereTheTruthIs) {
  std::shared_ptr<sim::World> world;
  auto clock = make_clock(true);
  DeviceSet d = sim::make_sim_devices_from_scene(sim::scene_path("corridor"), clock, 7, &world);
  ASSERT_TRUE(d.complete());
  auto* camera = dynamic_cast<sim::SimPtzCamera*>(d.camera.get());
  ASSERT_NE(camera, nullptr);
  const sim::Truth truth(world);
  const auto calib = sim::dev_calibration_from_scene(*world);
  MissionOptions o;
  o.duration_s = 30;
  o.max_listen_s = 0.5;
  int track_updates = 0, tracks_on_person = 0, tracks_elsewhere = 0, region_sets = 0, spots = 0;
  int spots_checked = 0;
  std::size_t regions_seen = 0;
  MissionHooks hooks;
  hooks.on_tracks = [&](const std::vector<Track>& tracks) {
    ++track_updates;
    const auto boxes = truth.person_boxes(camera->last_view());
    for (const Track& t : tracks) {
      const cv::Rect box(cv::Point(int(t.top_left.x_px), int(t.top_left.y_px)),
                         cv::Point(int(t.bottom_right.x_px), int(t.bottom_right.y_px)));
      bool on_person = false;
      for (const auto& b : boxes)
        if (!b.box.empty() && (box & b.box).area() > 0.3 * std::min(box.area(), b.box.area()))
          on_person = true;
      ++(on_person ? tracks_on_person : tracks_elsewhere);
    }
  };
  hooks.on_regions = [&](const std::vector<Region>& regions) {
    if (regions.empty()) return;
    ++region_sets;
    regions_seen = regions.size();
    for (const Region& r : regions) EXPECT_GE(r.outline.size(), 3u) << "region " << r.id;
  };
  hooks.on_spot = [&](const Eigen::Vector2d& px) {
    ++spots;
    const auto t = truth.spot_now(camera->last_view());
    if (!t.visible) return;
    ++spots_checked;
    EXPECT_LT((t.pixel - px).norm(), 2.0)
        << "spot at " << px.transpose() << ", truth " << t.pixel.transpose();
  };
  const MissionReport r = run_mission(d, calib, o, hooks);
  ASSERT_TRUE(r.status.ok()) << r.status.to_string();
  EXPECT_GT(track_updates, 0);
  EXPECT_GT(tracks_on_person, 0);
  EXPECT_LE(tracks_elsewhere, tracks_on_person / 10) << tracks_on_person << " on the person";
  EXPECT_GE(region_sets, 1);
  EXPECT_GT(regions_seen, 3u);
  EXPECT_GT(spots, 0);
  EXPECT_GT(spots_checked, 0);
}

TEST(MissionSim, InterlockRefusesToPutTheBeamOnAPersonBox) {
  std::shared_ptr<sim::World> world;
  auto clock = make_clock(true);
  DeviceSet d = sim::make_sim_devices_from_scene(sim::scene_path("corridor"), clock, 7, &world);
  const auto calib = sim::dev_calibration_from_scene(*world);
  SafetyInterlock lock(calib.extrinsics);
  // The person's box seen by the camera at rest, from the truth (the mission gets it from the
  // target detector), with the range bounds the mission uses.
  const sim::Truth truth(world);
  const sim::CameraView view{0, 0, 0, 0};
  const cv::Mat ids = truth.surface_id_map(view);
  int x0 = ids.cols, y0 = ids.rows, x1 = -1, y1 = -1;
  for (int y = 0; y < ids.rows; ++y)
    for (int x = 0; x < ids.cols; ++x)
      if (ids.at<int>(y, x) >= sim::kPersonIdBase)
        x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
  ASSERT_GT(x1, x0) << "the person is not in the wide view";
  CameraPose cam;
  cam.intrinsics = calib.intrinsics.at(0);
  lock.set_persons({person_zone(person_view(cv::Rect(cv::Point(x0, y0), cv::Point(x1, y1)), cam))});
  // Aim the beam at the person's chest (truth geometry): refused. Beside them on the end wall
  // and well clear of the box: allowed.
  const auto people = truth.people(0);
  ASSERT_FALSE(people.empty());
  const auto& person = people.front();
  const Eigen::Vector3d chest = person.feet_world + 0.7 * (person.head_world - person.feet_world);
  const auto at_person =
      geom::point_beam_at(calib.extrinsics, world->world_from_ldv().inverse() * chest);
  ASSERT_TRUE(at_person.has_value());
  const Status s = lock.check_pose(at_person->ptu);
  EXPECT_EQ(s.code(), StatusCode::out_of_range) << s.to_string();
  const Eigen::Vector3d wall = chest + Eigen::Vector3d(-2.5, 0, 5.5);
  const auto at_wall =
      geom::point_beam_at(calib.extrinsics, world->world_from_ldv().inverse() * wall);
  ASSERT_TRUE(at_wall.has_value());
  EXPECT_TRUE(lock.check_pose(at_wall->ptu).ok()) << lock.check_pose(at_wall->ptu).to_string();
}

// Somebody standing still shows a moving-target detector only the part of them that moved.
// The zone of such a torso lets the beam onto their head, nearer than the torso's height puts
// them; grown by the view's regions (vision::person_extent), it keeps the head out.
TEST(MissionSim, AStillPersonsTorsoGrownByTheViewsRegionsKeepsTheirHeadOut) {
  std::shared_ptr<sim::World> world;
  auto clock = make_clock(true);
  DeviceSet d = sim::make_sim_devices_from_scene(sim::scene_path("corridor"), clock, 7, &world);
  const auto calib = sim::dev_calibration_from_scene(*world);
  const sim::Truth truth(world);
  const sim::CameraView view{0, 0, 0, 0};
  const auto boxes = truth.person_boxes(view);
  ASSERT_FALSE(boxes.empty());
  const cv::Rect whole = boxes.front().box;
  ASSERT_GT(whole.height, 60);
  const cv::Rect torso(whole.x + whole.width / 3, whole.y + whole.height / 4, whole.width / 3,
                       whole.height / 3);
  CameraPose cam;
  cam.intrinsics = calib.intrinsics.at(0);
  const auto people = truth.people(0);
  ASSERT_FALSE(people.empty());
  const auto at_head = geom::point_beam_at(
      calib.extrinsics, world->world_from_ldv().inverse() * people.front().head_world);
  ASSERT_TRUE(at_head.has_value());
  SafetyInterlock lock(calib.extrinsics);
  lock.set_persons({person_zone(person_view(torso, cam))});
  EXPECT_TRUE(lock.check_pose(at_head->ptu).ok())
      << "the torso's zone alone already keeps the head out";
  sim::Renderer renderer(world);
  const cv::Rect grown = vision::person_extent(vision::segment_fast(renderer.render(view)), torso);
  EXPECT_GE((grown & whole).area(), 0.85 * whole.area()) << grown << " of " << whole;
  lock.set_persons({person_zone(person_view(grown, cam))});
  EXPECT_EQ(lock.check_pose(at_head->ptu).code(), StatusCode::out_of_range);
}

// A candidate whose spot cannot be found gives up its pointing once its budget is spent, instead
// of holding the mission; with no budget at all, nothing is measured and nothing listened to.
TEST(MissionSim, PointingPastItsBudgetGivesTheCandidateUp) {
  std::shared_ptr<sim::World> world;
  auto clock = make_clock(true);
  DeviceSet d = sim::make_sim_devices_from_scene(sim::scene_path("corridor"), clock, 7, &world);
  const auto calib = sim::dev_calibration_from_scene(*world);
  MissionOptions o;
  o.duration_s = 6;
  o.candidate_search_budget_s = 0;
  const MissionReport r = run_mission(d, calib, o, {});
  ASSERT_FALSE(r.selections.empty());
  const MissionSelection& s = r.selections.front();
  EXPECT_LT(s.chosen, 0);
  ASSERT_FALSE(s.candidates.empty());
  // Every candidate the interlock lets the beam go to gives up for its budget.
  int budget_spent = 0;
  for (const MissionCandidate& c : s.candidates) {
    EXPECT_FALSE(c.pointed) << c.label;
    const bool refused = c.note.find("interlock") != std::string::npos;
    const bool budget = c.note.find("budget") != std::string::npos;
    EXPECT_TRUE(refused || budget) << c.label << ": " << c.note;
    budget_spent += budget;
  }
  EXPECT_GT(budget_spent, 0);
}

}  // namespace
}  // namespace ldv::control
#endif
