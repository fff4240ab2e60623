#pragma once
// Small scenes for SIM-WORLD's tests: the shipped rig in front of a plain wall, optionally with a
// person standing or walking, built as JSON so every test states its geometry.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "ldv/geometry/pointing.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/world.h"

namespace ldv::sim::test {

inline nlohmann::json rig_json() {
  return nlohmann::json::parse(R"({
    "ldv": {"position": [-0.40, -1.2, 0.0212], "orientation_deg": [90.0, 0.3, 0.0]},
    "ptu": {"position": [0.0, -1.2, 0.0], "orientation_deg": [0.4, -0.3, 0.2],
            "mirror_normal": [-0.70710678, 0.0, 0.70710678], "mirror_offset_m": 0.03,
            "mirror_radius_m": 0.04},
    "camera": {"position": [0.95, -1.25, -0.25], "orientation_deg": [-0.8, 0.6, 0.3]}})");
}

// A plain, untextured wall at z = wall_z facing the rig (id 1), floor (id 2).
inline nlohmann::json wall_scene_json(double wall_z = 10.0, double grey = 0.3) {
  nlohmann::json j;
  j["name"] = "test wall";
  j["rig"] = rig_json();
  j["surfaces"] = nlohmann::json::array();
  j["surfaces"].push_back({{"id", 1},
                           {"name", "wall"},
                           {"type", "quad"},
                           {"corner", {-10.0, 0.0, wall_z}},
                           {"edge_u", {20.0, 0.0, 0.0}},
                           {"edge_v", {0.0, -6.0, 0.0}},
                           {"color", {grey, grey, grey}},
                           {"optics", {{"q_times_distance_m", 0.75}}},
                           {"modes", {{{"frequency_hz", 200.0}, {"q", 8.0}, {"gain", 1e-5}}}}});
  j["surfaces"].push_back({{"id", 2},
                           {"name", "floor"},
                           {"type", "quad"},
                           {"corner", {-10.0, 0.0, -2.0}},
                           {"edge_u", {0.0, 0.0, wall_z + 2.0}},
                           {"edge_v", {20.0, 0.0, 0.0}},
                           {"color", {0.4, 0.4, 0.4}}});
  return j;
}

inline std::shared_ptr<World> make_world(const nlohmann::json& j, std::uint64_t seed = 7) {
  return std::make_shared<World>(parse_scene(j.dump(), "test.json"), seed);
}

// PTU angles that put the beam through a world point (true rig).
inline geom::PanTilt aim_ptu(const World& w, const Eigen::Vector3d& target_world) {
  const Eigen::Vector3d t_ldv = w.world_from_ldv().inverse() * target_world;
  const auto sol = geom::point_beam_at(w.rig_extrinsics(), t_ldv);
  return sol ? sol->ptu : geom::PanTilt{};
}

// Camera pan/tilt that centres a world point (true rig).
inline geom::PanTilt aim_camera(const World& w, const Eigen::Vector3d& target_world) {
  const auto& rig = w.rig_extrinsics();
  const Eigen::Vector3d p = w.world_from_ldv().inverse() * target_world;
  const auto pt = geom::solve_pan_tilt_for_vector(rig.camera_r0, Eigen::Vector3d::UnitZ(),
                                                  (p - rig.camera_t_in_ldv_m).normalized(), {});
  return pt ? *pt : geom::PanTilt{};
}

}  // namespace ldv::sim::test
