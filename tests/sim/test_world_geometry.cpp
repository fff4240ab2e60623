// Beam tracing through the off-centre mirror, the corridor's Table 4 distances, occlusion by
// people, walking paths.
#include <gtest/gtest.h>

#include "ldv/sim/truth.h"
#include "test_world_support.h"

namespace ldv::sim {
namespace {

using nlohmann::json;

TEST(WorldGeometry, BeamHitAgreesWithLaserRayAndPlane) {
  auto w = test::make_world(test::wall_scene_json(10.0));
  for (double pan_deg : {-3.0, 0.0, 2.5}) {
    for (double tilt_deg : {-4.0, 0.0, 3.0}) {
      const double pan = geom::deg_to_rad(pan_deg), tilt = geom::deg_to_rad(tilt_deg);
      const BeamHit hit = w->trace_beam(pan, tilt, 0.0);
      ASSERT_TRUE(hit.hit) << pan_deg << " " << tilt_deg;
      EXPECT_EQ(hit.surface_id, 1);
      // Independently: the geometry library's ray, carried into W, meets the plane z = 10.
      const auto ray = geom::laser_ray(w->rig_extrinsics(), pan, tilt);
      ASSERT_TRUE(ray.has_value());
      const geom::Rigid3& wl = w->world_from_ldv();
      const Eigen::Vector3d o = wl * ray->virtual_source_in_ldv;
      const Eigen::Vector3d d = wl.rotation * ray->direction_in_ldv;
      const double t = (10.0 - o.z()) / d.z();
      const Eigen::Vector3d p = o + t * d;
      EXPECT_NEAR((hit.point_world - p).norm(), 0.0, 1e-9) << pan_deg << " " << tilt_deg;
      // D is the optical path lens -> mirror -> point = |P - O'_L|.
      EXPECT_NEAR(hit.distance_m, t, 1e-9);
      EXPECT_NEAR(hit.incidence_cos, std::abs(d.z()), 1e-9);
    }
  }
}

TEST(WorldGeometry, BeamMissesTheMirrorAtGrazingAngles) {
  auto w = test::make_world(test::wall_scene_json(10.0));
  // Panning the 45 degree mirror by 40 degrees moves the beam's spot on it outside the disc.
  const BeamHit hit = w->trace_beam(geom::deg_to_rad(40.0), 0.0, 0.0);
  EXPECT_FALSE(hit.hit);
  EXPECT_TRUE(hit.missed_mirror);
}

// Table 4's ground-truth distances (NOTES 5) at the labelled surfaces of corridor.json.
TEST(WorldGeometry, CorridorReproducesTable4Distances) {
  auto w = std::make_shared<World>(load_scene(scene_path("corridor")), 1);
  struct Target {
    const char* label;
    Eigen::Vector3d point;
    int surface;
    double gt_m;
  };
  const std::vector<Target> targets = {
      {"L1 wall", {-0.3, -2.2, 30.25}, 1, 30.63},
      {"L2 mirror", {0.6, -1.35, 30.24}, 8, 30.63},
      {"L3 metal box", {0.55, -0.4, 29.95}, 9, 30.32},
      {"L4 side wall", {-0.9, -1.6, 22.8}, 4, 23.16},
      {"L8 chalkboard", {0.25, -1.2, 27.405}, 10, 27.74},
      {"L9 wood side", {1.0, -1.5, 27.4}, 12, 27.74},
  };
  for (const auto& t : targets) {
    const geom::PanTilt pt = test::aim_ptu(*w, t.point);
    // At a time when the speaker is out of the way of all these beams.
    const BeamHit hit = w->trace_beam(pt.pan_rad, pt.tilt_rad, 0.0);
    ASSERT_TRUE(hit.hit) << t.label;
    EXPECT_EQ(hit.surface_id, t.surface) << t.label;
    EXPECT_LT((hit.point_world - t.point).norm(), 1e-6) << t.label;
    EXPECT_NEAR(hit.distance_m, t.gt_m, 0.35) << t.label;
    ASSERT_NE(hit.surface, nullptr);
    EXPECT_GE(hit.surface->optics.return_q_times_distance_m, 0.7) << t.label;
    EXPECT_LE(hit.surface->optics.return_q_times_distance_m, 1.3) << t.label;
  }
}

TEST(WorldGeometry, LabTargetsAtTable2DistancesAreReachableAndRetro) {
  auto w = std::make_shared<World>(load_scene(scene_path("lab")), 1);
  int found = 0;
  for (const auto& s : w->scene().surfaces) {
    if (!s.optics.retro_reflective) continue;
    const geom::PanTilt pt = test::aim_ptu(*w, s.box_center_world);
    const BeamHit hit = w->trace_beam(pt.pan_rad, pt.tilt_rad, 0.0);
    ASSERT_TRUE(hit.hit) << s.name;
    EXPECT_EQ(hit.surface_id, s.id) << s.name;
    EXPECT_TRUE(hit.optics.retro_reflective);
    EXPECT_NEAR(hit.optics.return_q_times_distance_m, 186.0, 1e-9);
    // The name carries the Table 2 distance.
    const double nominal = std::stod(s.name.substr(s.name.find_first_of("0123456789")));
    EXPECT_NEAR(hit.distance_m, nominal, 0.02 * nominal) << s.name;
    // And the camera sees it (nothing in between).
    const Eigen::Vector3d cam = w->world_from_camera(0, 0).translation;
    EXPECT_TRUE(w->line_of_sight(cam, hit.point_world, 0.0, 0.01)) << s.name;
    ++found;
  }
  EXPECT_EQ(found, 8);
}

json scene_with_person(const json& path, bool loop = false) {
  json j = test::wall_scene_json(10.0);
  j["people"] = json::array();
  j["people"].push_back(
      {{"id", 3}, {"name", "walker"}, {"path", path}, {"loop", loop}, {"talking", {{1.0, 2.0}}}});
  return j;
}

TEST(WorldGeometry, PeopleWalkTheirPathsWithPauses) {
  const json path = json::parse(R"([{"position": [0, 0, 4], "speed_m_s": 1.0, "pause_s": 2.0},
                                    {"position": [3, 0, 4], "speed_m_s": 0.5, "pause_s": 1.0}])");
  auto w = test::make_world(scene_with_person(path, true));
  auto at = [&](double t) { return w->people_at(t).at(0); };
  EXPECT_NEAR((at(1.0).feet_world - Eigen::Vector3d(0, 0, 4)).norm(), 0, 1e-12);  // pausing
  EXPECT_FALSE(at(1.0).walking);
  EXPECT_NEAR((at(3.5).feet_world - Eigen::Vector3d(1.5, 0, 4)).norm(), 0, 1e-12);  // walking
  EXPECT_TRUE(at(3.5).walking);
  EXPECT_NEAR(at(3.5).facing_world.x(), 1.0, 1e-12);
  EXPECT_NEAR((at(5.5).feet_world - Eigen::Vector3d(3, 0, 4)).norm(), 0, 1e-12);  // second pause
  // Back at 0.5 m/s: 3 m in 6 s, then the cycle (2 + 3 + 1 + 6 = 12 s) repeats.
  EXPECT_NEAR((at(9.0).feet_world - Eigen::Vector3d(1.5, 0, 4)).norm(), 0, 1e-12);
  EXPECT_NEAR((at(13.0).feet_world - at(1.0).feet_world).norm(), 0, 1e-12);
  EXPECT_TRUE(at(1.5).talking);
  EXPECT_FALSE(at(2.5).talking);
  // Head above the feet (y down) at height - head radius.
  EXPECT_NEAR(at(1.0).head_world.y(), -(1.75 - 0.11), 1e-12);
}

TEST(WorldGeometry, PersonOccludesTheBeam) {
  // The person stands on the beam's path from t = 0 to 5 s, then walks away sideways.
  const json path = json::parse(R"([{"position": [0.0, 0, 5], "speed_m_s": 2.0, "pause_s": 5.0},
                                    {"position": [4.0, 0, 5]}])");
  auto w = test::make_world(scene_with_person(path));
  const geom::PanTilt pt = test::aim_ptu(*w, Eigen::Vector3d(0.0, -1.2, 10.0));
  const BeamHit blocked = w->trace_beam(pt.pan_rad, pt.tilt_rad, 1.0);
  ASSERT_TRUE(blocked.hit);
  EXPECT_EQ(blocked.person_id, 3);
  EXPECT_EQ(blocked.surface_id, -1);
  EXPECT_NEAR(blocked.point_world.z(), 5.0 - 0.2, 0.05);  // front of the 0.2 m body
  const BeamHit clear = w->trace_beam(pt.pan_rad, pt.tilt_rad, 10.0);
  ASSERT_TRUE(clear.hit);
  EXPECT_EQ(clear.person_id, -1);
  EXPECT_EQ(clear.surface_id, 1);
}

TEST(WorldGeometry, PersonHidesTheSpotFromTheCameraOnly) {
  // Near the rig the camera's line of sight and the beam are ~1 m apart: a person in front of the
  // camera hides the spot without blocking the beam.
  const json path = json::parse(R"([{"position": [0.95, 0, 1.6], "pause_s": 5.0},
                                    {"position": [3.0, 0, 1.6]}])");
  auto w = test::make_world(scene_with_person(path));
  Truth truth(w);
  const geom::PanTilt pt = test::aim_ptu(*w, Eigen::Vector3d(0.3, -1.2, 10.0));
  const geom::PanTilt cam = test::aim_camera(*w, Eigen::Vector3d(0.3, -1.2, 10.0));
  CameraView view{cam.pan_rad, cam.tilt_rad, 2000, 1.0};
  const SpotTruth hidden = truth.spot(view, pt.pan_rad, pt.tilt_rad);
  EXPECT_TRUE(hidden.hit.hit);
  EXPECT_EQ(hidden.hit.surface_id, 1);  // the beam reaches the wall
  EXPECT_TRUE(hidden.in_image);
  EXPECT_FALSE(hidden.visible);
  view.time_s = 10.0;  // walked away
  const SpotTruth seen = truth.spot(view, pt.pan_rad, pt.tilt_rad);
  EXPECT_TRUE(seen.visible);
  // The renderer agrees: no spot drawn while hidden.
  w->set_beam_state(pt.pan_rad, pt.tilt_rad, true, 2580, 0.0);
  Renderer r(w);
  view.time_s = 1.0;
  (void)r.render(view);
  EXPECT_FALSE(r.last_spot().visible);
  EXPECT_FALSE(r.last_spot().drawn);
  view.time_s = 10.0;
  (void)r.render(view);
  EXPECT_TRUE(r.last_spot().drawn);
}

TEST(WorldGeometry, BoardCornersFollowItsPose) {
  auto w = test::make_world(test::wall_scene_json(10.0));
  EXPECT_TRUE(w->board_corners_world().empty());
  geom::Rigid3 pose;
  pose.rotation = rotation_from_pan_tilt_roll(geom::deg_to_rad(20), geom::deg_to_rad(-10), 0);
  pose.translation = Eigen::Vector3d(0.2, -1.5, 4.0);
  const std::uint64_t v0 = w->static_version();
  w->set_board_pose(pose);
  EXPECT_GT(w->static_version(), v0);
  const auto corners = w->board_corners_world();
  const BoardSpec& b = w->scene().board;
  ASSERT_EQ(corners.size(), std::size_t(b.cols * b.rows));
  EXPECT_NEAR((corners[0] - pose.translation).norm(), 0, 1e-12);
  EXPECT_NEAR((corners[1] - corners[0]).norm(), b.square_m, 1e-12);
  // The beam aimed at a corner hits the board there.
  const geom::PanTilt pt = test::aim_ptu(*w, corners[10]);
  const BeamHit hit = w->trace_beam(pt.pan_rad, pt.tilt_rad, 0.0);
  EXPECT_EQ(hit.surface_id, kBoardId);
  EXPECT_LT((hit.point_world - corners[10]).norm(), 1e-6);
  w->remove_board();
  EXPECT_EQ(w->trace_beam(pt.pan_rad, pt.tilt_rad, 0.0).surface_id, 1);
}

TEST(WorldGeometry, IntrinsicsFollowTheZoomLaw) {
  auto w = test::make_world(test::wall_scene_json());
  EXPECT_NEAR(w->intrinsics_at_zoom(0).fx_px, 938.0, 1e-9);
  EXPECT_NEAR(w->intrinsics_at_zoom(16384).fx_px, 27450.0, 1e-6);
  double last = 0;
  for (int z = 0; z <= 16384; z += 1024) {
    const double f = w->focal_px_at_zoom(z);
    EXPECT_GT(f, last);
    last = f;
  }
  EXPECT_LT(std::abs(w->intrinsics_at_zoom(16384).k1), std::abs(w->intrinsics_at_zoom(0).k1));
}

}  // namespace
}  // namespace ldv::sim
