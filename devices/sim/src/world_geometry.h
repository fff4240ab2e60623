#pragma once
// Ray-casting primitives shared by the World and the renderer (private to ldv_sim): every
// surface becomes one or more parallelograms (boxes: six), people become a capsule body and a
// sphere head, the board one parallelogram. Intersections are analytic.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "ldv/sim/world.h"

namespace ldv::sim::detail {

struct Quad {
  Eigen::Vector3d corner;
  Eigen::Vector3d edge_u, edge_v;
  Eigen::Vector3d normal;          // unit, edge_u x edge_v
  Eigen::Vector3d dual_u, dual_v;  // s = dual_u . (p - corner), t = dual_v . (p - corner)
  double plane_d = 0;              // normal . p = plane_d
  double len_u = 1, len_v = 1;
  int id = kNoSurface;
  int face = 0;
  const SurfaceSpec* surface = nullptr;
};

Quad make_quad(const Eigen::Vector3d& corner, const Eigen::Vector3d& edge_u,
               const Eigen::Vector3d& edge_v, int id, int face, const SurfaceSpec* surface);

struct PersonShape {
  int id = 0;
  const PersonSpec* spec = nullptr;
  Eigen::Vector3d seg_a, seg_b;  // capsule axis, feet end and shoulder end
  double body_r = 0.2;
  Eigen::Vector3d head_c;
  double head_r = 0.1;
  double hip_y = 0;  // world y of the hips (trousers below, y down)
  Eigen::Vector3d facing;
  Eigen::Vector3d box_min, box_max;  // world AABB
};

struct Geometry {
  std::vector<Quad> quads;
  Eigen::Vector3d bounds_min, bounds_max;
};

Geometry build_geometry(const Scene& scene);
std::vector<PersonShape> person_shapes(const Scene& scene, const std::vector<PersonState>& people);
Quad board_quad(const BoardSpec& board, const geom::Rigid3& world_from_board);

// Board colour at board-plane coordinates (x, y) in metres: 0 black, 1 white.
double board_albedo(const BoardSpec& board, double x_m, double y_m);

bool intersect_quad(const Quad& q, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                    double t_max, RayHit* hit);
bool intersect_person(const PersonShape& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                      double t_min, double t_max, RayHit* hit);

// Nearest hit among quads, the board (if any) and the people (if any).
bool cast(const Geometry& g, const Quad* board, const std::vector<PersonShape>* people,
          const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max,
          RayHit* hit);

}  // namespace ldv::sim::detail
