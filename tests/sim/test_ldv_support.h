#pragma once
// A small scene built in code for the LDV tests (independent of the asset scenes): the LDV looks
// along world +X into a 45-degree mirror on the PTU that sends the beam forward (+Z); square
// targets face the rig at chosen distances and directions; one person stands beside the
// "speech" panel and talks.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "ldv/devices/clock.h"
#include "ldv/geometry/pointing.h"
#include "ldv/sim/sim_ldv.h"
#include "ldv/sim/world.h"

namespace ldv::sim::test {

constexpr int kRetro10 = 1, kRetro30 = 2, kRetro80 = 3, kWall30 = 4, kSpeechPanel = 5;
constexpr int kTalker = 7;
inline const Eigen::Vector3d kMouthWorld(2.0, -1.6, 11.0);

inline Eigen::Vector3d rig_origin() {
  return Eigen::Vector3d(0, -1.2, 0);
}

// Centre of a target at distance d (from the rig) in direction pan_deg (+ right).
inline Eigen::Vector3d target_centre(double d, double pan_deg) {
  const double a = pan_deg * 3.14159265358979323846 / 180.0;
  return rig_origin() + Eigen::Vector3d(d * std::sin(a), 0, d * std::cos(a));
}

inline SurfaceSpec square(int id, const std::string& name, const Eigen::Vector3d& centre,
                          double size_m, SurfaceOptics optics) {
  SurfaceSpec s;
  s.id = id;
  s.name = name;
  s.shape = ShapeKind::quad;
  // Facing the rig: a vertical square perpendicular to the line of sight.
  const Eigen::Vector3d to_rig = (rig_origin() - centre).normalized();
  const Eigen::Vector3d u = Eigen::Vector3d::UnitY().cross(to_rig).normalized();
  const Eigen::Vector3d v = Eigen::Vector3d::UnitY();
  s.corner_world = centre - 0.5 * size_m * (u + v);
  s.edge_u_world = size_m * u;
  s.edge_v_world = size_m * v;
  s.optics = optics;
  s.mobility_m_s_per_pa = 0.0;
  return s;
}

inline Scene ldv_test_scene(bool with_talker = true) {
  Scene sc;
  sc.name = "ldv-test";
  // L: +Z_L along world +X, +Y_L down, X_L towards world -Z (right-handed).
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(0, 0, -1);
  r.col(1) = Eigen::Vector3d(0, 1, 0);
  r.col(2) = Eigen::Vector3d(1, 0, 0);
  sc.rig.world_from_ldv = {r, rig_origin()};
  sc.rig.world_from_ptu_base = {Eigen::Matrix3d::Identity(),
                                rig_origin() + Eigen::Vector3d(0.15, 0, 0)};
  sc.rig.world_from_camera_base = {Eigen::Matrix3d::Identity(),
                                   rig_origin() + Eigen::Vector3d(0.5, -0.3, 0)};
  sc.rig.mirror_normal_in_ptu = Eigen::Vector3d(-1, 0, 1).normalized();
  sc.rig.mirror_offset_in_ptu_m = 0.01;
  sc.rig.mirror_radius_m = 0.08;
  sc.surfaces.push_back(square(kRetro10, "retro 10 m", target_centre(10, -20), 0.6, {true, 186}));
  sc.surfaces.push_back(square(kRetro30, "retro 30 m", target_centre(30, -8), 1.0, {true, 186}));
  sc.surfaces.push_back(square(kRetro80, "retro 80 m", target_centre(80, 0), 2.0, {true, 186}));
  SurfaceSpec wall = square(kWall30, "wall 30 m", target_centre(30, 8), 2.0, {false, 1.0});
  sc.surfaces.push_back(wall);
  // A light panel 12 m away beside the talker, retro-taped, flat response (no modes) so the
  // velocity is mobility * pressure.
  SurfaceSpec panel = square(kSpeechPanel, "speech panel", target_centre(12, 15), 1.0, {true, 186});
  panel.mobility_m_s_per_pa = 1e-3;
  sc.surfaces.push_back(panel);
  if (with_talker) {
    PersonSpec p;
    p.id = kTalker;
    p.name = "talker";
    Waypoint w;
    w.position_world = Eigen::Vector3d(kMouthWorld.x(), 0.0, kMouthWorld.z());
    p.path = {w};
    p.speech_file = "phrase_a.wav";
    p.speech_level_db_spl_1m = 60;
    p.talking = {{0.0, 1000.0}};
    sc.people.push_back(p);
  }
  return sc;
}

// PTU angles that put the beam on a world point (the true rig; tests may use truth).
inline geom::PanTilt aim_at(const World& world, const Eigen::Vector3d& point_world) {
  const Eigen::Vector3d in_ldv = world.world_from_ldv().inverse() * point_world;
  const auto sol = geom::point_beam_at(world.rig_extrinsics(), in_ldv);
  EXPECT_TRUE(sol.has_value());
  return sol ? sol->ptu : geom::PanTilt{};
}

struct Rig {
  std::shared_ptr<World> world;
  std::shared_ptr<FastClock> clock;
  std::shared_ptr<Vibrometer> ldv;
};

inline Rig make_rig(std::uint64_t seed, bool with_talker = true,
                    const LevelModelParams& params = {}) {
  Rig r;
  r.world = std::make_shared<World>(ldv_test_scene(with_talker), seed);
  r.clock = std::make_shared<FastClock>();
  r.ldv = make_sim_vibrometer(r.world, r.clock, seed, params);
  return r;
}

// Points the (stationary) PTU at a world point, keeping laser and focus.
inline void point(Rig& r, const Eigen::Vector3d& p) {
  const geom::PanTilt a = aim_at(*r.world, p);
  const BeamState s = r.world->beam_state_at(r.clock->now_s());
  r.world->set_beam_state(a.pan_rad, a.tilt_rad, s.laser_on, s.focus_step, r.clock->now_s());
}

}  // namespace ldv::sim::test
