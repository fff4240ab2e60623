// Scene files: the shipped scenes load and hold the paper's geometry; every malformed field gives
// an error naming the file and the field.
#include <gtest/gtest.h>

#include <fstream>

#include "ldv/sim/scene.h"
#include "test_world_support.h"

namespace ldv::sim {
namespace {

using nlohmann::json;

json base_scene() {
  json j = test::wall_scene_json();
  j["people"] = json::parse(R"([{"id": 0, "name": "p", "path": [{"position": [0, 0, 5]}],
                                 "speech_file": "speech/does_not_exist.wav",
                                 "talking": [[0, 1]]}])");
  j["noise"] = json::parse(R"([{"position": [0, -2, 3], "level_db_spl_1m": 40, "kind": "pink"}])");
  j["devices"] =
      json::parse(R"({"ptz": {}, "ptu": {}, "ldv": {"focus_table": [[10, 2581], [20, 2769]]}})");
  j["board"] = json::parse(R"({"present": true, "position": [0, -1.5, 4]})");
  return j;
}

// Parses j and returns the SceneError message ("" if it parsed).
std::string error_of(const json& j) {
  try {
    (void)parse_scene(j.dump(), "test.json");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(WorldScene, BaseSceneParses) {
  const Scene s = parse_scene(base_scene().dump(), "test.json");
  EXPECT_EQ(s.surfaces.size(), 2u);
  EXPECT_EQ(s.people.size(), 1u);
  ASSERT_EQ(s.ldv_focus_table.size(), 2u);
  EXPECT_DOUBLE_EQ(s.ldv_focus_table[1].step, 2769);
  EXPECT_EQ(s.ldv_params_json, "{}");  // focus_table is taken out for the LDV model
  EXPECT_TRUE(s.board.present);
}

struct BadField {
  const char* what;
  std::function<void(json&)> edit;
  const char* expected;  // substring of the message
};

TEST(WorldScene, EachMalformedFieldIsNamed) {
  const std::vector<BadField> cases = {
      {"mode q", [](json& j) { j["surfaces"][0]["modes"][0]["q"] = 0; },
       "test.json:surfaces[0].modes[0].q: must be > 0"},
      {"mode frequency missing",
       [](json& j) { j["surfaces"][0]["modes"][0].erase("frequency_hz"); },
       "test.json:surfaces[0].modes[0].frequency_hz: missing"},
      {"mode gain", [](json& j) { j["surfaces"][0]["modes"][0]["gain"] = -1; },
       "surfaces[0].modes[0].gain: must be >= 0"},
      {"type", [](json& j) { j["surfaces"][1]["type"] = "sphere"; }, "surfaces[1].type: must be"},
      {"colour range",
       [](json& j) {
         j["surfaces"][0]["color"] = {0.2, 1.5, 0.1};
       },
       "surfaces[0].color: colour components must be in [0, 1]"},
      {"colour length",
       [](json& j) {
         j["surfaces"][0]["color"] = {0.2, 0.5};
       },
       "surfaces[0].color: must be an array of 3 numbers"},
      {"unknown key",
       [](json& j) {
         j["surfaces"][0]["colour"] = {0.2, 0.5, 0.1};
       },
       "surfaces[0].colour: unknown key"},
      {"parallel edges",
       [](json& j) {
         j["surfaces"][0]["edge_v"] = {5.0, 0.0, 0.0};
       },
       "surfaces[0].edge_v: must not be parallel to edge_u"},
      {"box size",
       [](json& j) {
         j["surfaces"][1] = json::parse(R"({"type": "box", "center": [0,0,3], "size": [1,0,1]})");
       },
       "surfaces[1].size: all three sizes must be > 0"},
      {"texture kind",
       [](json& j) {
         j["surfaces"][0]["texture"] = {{"kind", "marble"}};
       },
       "surfaces[0].texture.kind: unknown texture 'marble'"},
      {"optics", [](json& j) { j["surfaces"][0]["optics"]["q_times_distance_m"] = -0.7; },
       "surfaces[0].optics.q_times_distance_m: must be > 0"},
      {"duplicate id", [](json& j) { j["surfaces"][1]["id"] = 1; },
       "surfaces[1].id: duplicate surface id 1"},
      {"mirror normal missing", [](json& j) { j["rig"]["ptu"].erase("mirror_normal"); },
       "test.json:rig.ptu.mirror_normal: missing"},
      {"mirror normal zero",
       [](json& j) {
         j["rig"]["ptu"]["mirror_normal"] = {0, 0, 0};
       },
       "rig.ptu.mirror_normal: must not be the zero vector"},
      {"rig pose", [](json& j) { j["rig"]["camera"]["position"] = "here"; },
       "rig.camera.position: must be an array of 3 numbers"},
      {"empty path", [](json& j) { j["people"][0]["path"] = json::array(); },
       "people[0].path: needs at least one waypoint"},
      {"speed", [](json& j) { j["people"][0]["path"][0]["speed_m_s"] = 0; },
       "people[0].path[0].speed_m_s: must be > 0"},
      {"talk order",
       [](json& j) {
         j["people"][0]["talking"] = {{2.0, 1.0}};
       },
       "people[0].talking[0][1]: end must be after start"},
      {"talk overlap",
       [](json& j) {
         j["people"][0]["talking"] = {{0.0, 2.0}, {1.0, 3.0}};
       },
       "people[0].talking[1]: intervals must be sorted and not overlap"},
      {"speech level", [](json& j) { j["people"][0]["level_db_spl_1m"] = 200; },
       "people[0].level_db_spl_1m: must be in [0, 130] dB SPL"},
      {"noise kind", [](json& j) { j["noise"][0]["kind"] = "white"; }, "noise[0].kind: must be"},
      {"ptu resolution", [](json& j) { j["devices"]["ptu"]["resolution_deg"] = -0.01; },
       "devices.ptu.resolution_deg: must be > 0"},
      {"ptu limits",
       [](json& j) {
         j["devices"]["ptu"]["pan_min_deg"] = 10;
         j["devices"]["ptu"]["pan_max_deg"] = 5;
       },
       "devices.ptu.pan_max_deg: must be > pan_min_deg"},
      {"ptz zoom law", [](json& j) { j["devices"]["ptz"]["focal_tele_px"] = 500; },
       "devices.ptz.focal_tele_px: must be >= focal_wide_px"},
      {"ptz width type", [](json& j) { j["devices"]["ptz"]["width_px"] = 640.5; },
       "devices.ptz.width_px: must be an integer"},
      {"focus table order", [](json& j) { j["devices"]["ldv"]["focus_table"][1][0] = 5; },
       "devices.ldv.focus_table[1][0]: distances must increase"},
      {"board cols", [](json& j) { j["board"]["cols"] = 1; }, "board.cols: must be in [2, 50]"},
      {"board position", [](json& j) { j["board"].erase("position"); }, "board.position: missing"},
      {"top-level unknown", [](json& j) { j["surface"] = json::array(); },
       "test.json:surface: unknown key"},
      {"rig missing", [](json& j) { j.erase("rig"); }, "test.json:rig: missing"},
  };
  for (const auto& c : cases) {
    json j = base_scene();
    c.edit(j);
    const std::string msg = error_of(j);
    EXPECT_NE(msg.find(c.expected), std::string::npos)
        << c.what << ": expected \"" << c.expected << "\" in \"" << msg << "\"";
  }
}

TEST(WorldScene, BadJsonAndMissingFileAreNamed) {
  try {
    (void)parse_scene("{\"name\": ", "broken.json");
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json: not valid JSON"), std::string::npos)
        << e.what();
  }
  try {
    (void)load_scene("/nonexistent/dir/none.json");
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("none.json: cannot open"), std::string::npos) << e.what();
  }
}

TEST(WorldScene, MissingSpeechFileIsAnErrorOnlyWhenAsked) {
  const Scene s = parse_scene(base_scene().dump(), "test.json");  // loads fine
  try {
    (void)s.speech_path(s.people[0]);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("test.json:people[0].speech_file"), std::string::npos)
        << e.what();
  }
}

TEST(WorldScene, ShippedScenesLoad) {
  for (const char* name : {"corridor", "lab"}) {
    const Scene s = load_scene(scene_path(name));
    EXPECT_EQ(s.name, name);
    EXPECT_GT(s.surfaces.size(), 5u);
    EXPECT_EQ(s.ptz.width_px, 640);
    EXPECT_DOUBLE_EQ(s.ptz.focal_wide_px, 938.0);
    EXPECT_DOUBLE_EQ(s.ptz.focal_tele_px, 27450.0);
    EXPECT_NEAR(geom::rad_to_deg(s.ptu.resolution_rad), 0.012857, 1e-9);
    ASSERT_FALSE(s.people.empty());
    EXPECT_FALSE(s.people[0].speech_file.empty());
  }
}

TEST(WorldScene, ScenePathTakesANameOrAPath) {
  const auto by_name = scene_path("corridor");
  EXPECT_EQ(by_name.filename(), "corridor.json");
  EXPECT_EQ(by_name.parent_path().filename(), "scenes");
  EXPECT_TRUE(std::filesystem::exists(by_name)) << by_name;
  EXPECT_EQ(scene_path("corridor.json"), by_name);
  // A path with a folder part is the user's, as given (relative to the working directory).
  EXPECT_EQ(scene_path("assets/scenes/corridor.json"), "assets/scenes/corridor.json");
  EXPECT_EQ(scene_path("/tmp/no-such-scene.json"), "/tmp/no-such-scene.json");
}

TEST(WorldScene, RigExtrinsicsMapThePosesIntoL) {
  const Scene s = load_scene(scene_path("corridor"));
  const geom::RigExtrinsics r = s.rig_extrinsics();
  // The camera's optical centre, mapped back to W, is where the file puts it.
  const Eigen::Vector3d cam_w = s.world_from_ldv() * r.camera_t_in_ldv_m;
  EXPECT_NEAR((cam_w - Eigen::Vector3d(0.95, -1.25, -0.25)).norm(), 0.0, 1e-12);
  const Eigen::Vector3d ptu_w = s.world_from_ldv() * r.ptu_t_in_ldv_m;
  EXPECT_NEAR((ptu_w - Eigen::Vector3d(0.0, -1.2, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(r.mirror_offset_in_ptu_m, 0.03, 1e-12);
  // At PTU zero the beam leaves roughly along +Z of W (down the corridor).
  const auto ray = geom::laser_ray(r, 0.0, 0.0);
  ASSERT_TRUE(ray.has_value());
  const Eigen::Vector3d dir_w = s.world_from_ldv().rotation * ray->direction_in_ldv;
  EXPECT_GT(dir_w.z(), 0.99) << dir_w.transpose();
  // Baseline |O_C - O'_L| about 1 m (NOTES 3).
  const double baseline = (r.camera_t_in_ldv_m - ray->virtual_source_in_ldv).norm();
  EXPECT_NEAR(baseline, 1.0, 0.1);
}

}  // namespace
}  // namespace ldv::sim
