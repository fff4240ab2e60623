// Analytic ray intersections for the simulated world.
#include "world_geometry.h"

#include <algorithm>
#include <cmath>

namespace ldv::sim::detail {

Quad make_quad(const Eigen::Vector3d& corner, const Eigen::Vector3d& edge_u,
               const Eigen::Vector3d& edge_v, int id, int face, const SurfaceSpec* surface) {
  Quad q;
  q.corner = corner;
  q.edge_u = edge_u;
  q.edge_v = edge_v;
  q.normal = edge_u.cross(edge_v).normalized();
  q.plane_d = q.normal.dot(corner);
  // Dual basis in the plane: dual_u . edge_u = 1, dual_u . edge_v = 0 (and vice versa).
  const double uu = edge_u.dot(edge_u), uv = edge_u.dot(edge_v), vv = edge_v.dot(edge_v);
  const double det = uu * vv - uv * uv;
  q.dual_u = (vv * edge_u - uv * edge_v) / det;
  q.dual_v = (uu * edge_v - uv * edge_u) / det;
  q.len_u = edge_u.norm();
  q.len_v = edge_v.norm();
  q.id = id;
  q.face = face;
  q.surface = surface;
  return q;
}

Geometry build_geometry(const Scene& scene) {
  Geometry g;
  g.bounds_min = Eigen::Vector3d::Constant(1e300);
  g.bounds_max = Eigen::Vector3d::Constant(-1e300);
  auto grow = [&](const Eigen::Vector3d& p) {
    g.bounds_min = g.bounds_min.cwiseMin(p);
    g.bounds_max = g.bounds_max.cwiseMax(p);
  };
  for (const auto& s : scene.surfaces) {
    if (s.shape == ShapeKind::quad) {
      g.quads.push_back(make_quad(s.corner_world, s.edge_u_world, s.edge_v_world, s.id, 0, &s));
      grow(s.corner_world);
      grow(s.corner_world + s.edge_u_world + s.edge_v_world);
      continue;
    }
    // Box: six faces with outward normals (edge_u x edge_v points out).
    const Eigen::Matrix3d& r = s.box_rotation;
    const Eigen::Vector3d h = s.box_half_extents_m;
    const Eigen::Vector3d ax = r.col(0) * h.x(), ay = r.col(1) * h.y(), az = r.col(2) * h.z();
    const Eigen::Vector3d c = s.box_center_world;
    struct F {
      Eigen::Vector3d n, u, v;
    };
    const F faces[6] = {{az, ax, ay},  {-az, ay, ax}, {ax, ay, az},
                        {-ax, az, ay}, {ay, az, ax},  {-ay, ax, az}};
    for (int f = 0; f < 6; ++f) {
      const Eigen::Vector3d corner = c + faces[f].n - faces[f].u - faces[f].v;
      g.quads.push_back(make_quad(corner, 2 * faces[f].u, 2 * faces[f].v, s.id, f, &s));
    }
    grow(c - ax.cwiseAbs() - ay.cwiseAbs() - az.cwiseAbs());
    grow(c + ax.cwiseAbs() + ay.cwiseAbs() + az.cwiseAbs());
  }
  return g;
}

std::vector<PersonShape> person_shapes(const Scene& scene, const std::vector<PersonState>& people) {
  std::vector<PersonShape> out;
  const Eigen::Vector3d up(0, -1, 0);
  for (const auto& st : people) {
    const PersonSpec* spec = scene.person(st.id);
    if (!spec || !st.visible) continue;
    PersonShape p;
    p.id = st.id;
    p.spec = spec;
    p.body_r = spec->body_radius_m;
    p.head_r = spec->head_radius_m;
    const double shoulder_h = spec->height_m - 2.0 * spec->head_radius_m - 0.04;
    p.seg_a = st.feet_world + up * p.body_r;
    p.seg_b = st.feet_world + up * std::max(p.body_r, shoulder_h - p.body_r);
    p.head_c = st.head_world;
    p.hip_y = st.feet_world.y() - 0.5 * spec->height_m;
    p.facing = st.facing_world;
    const Eigen::Vector3d rr = Eigen::Vector3d::Constant(std::max(p.body_r, p.head_r));
    p.box_min = st.feet_world.cwiseMin(p.head_c) - rr;
    p.box_max = st.feet_world.cwiseMax(p.head_c) + rr;
    out.push_back(p);
  }
  return out;
}

Quad board_quad(const BoardSpec& b, const geom::Rigid3& world_from_board) {
  const double x0 = -b.square_m - b.margin_m, y0 = -b.square_m - b.margin_m;
  const double w = (b.cols + 1) * b.square_m + 2 * b.margin_m;
  const double h = (b.rows + 1) * b.square_m + 2 * b.margin_m;
  const Eigen::Matrix3d& r = world_from_board.rotation;
  Quad q = make_quad(world_from_board * Eigen::Vector3d(x0, y0, 0), r.col(0) * w, r.col(1) * h,
                     kBoardId, 0, nullptr);
  return q;
}

double board_albedo(const BoardSpec& b, double x, double y) {
  // Squares span [-square, cols * square] x [-square, rows * square]; the margin is white.
  if (x < -b.square_m || y < -b.square_m || x > b.cols * b.square_m || y > b.rows * b.square_m)
    return 1.0;
  const long i = static_cast<long>(std::floor(x / b.square_m));
  const long j = static_cast<long>(std::floor(y / b.square_m));
  return ((i + j) & 1) ? 1.0 : 0.0;
}

bool intersect_quad(const Quad& q, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                    double t_max, RayHit* hit) {
  const double denom = q.normal.dot(d);
  if (std::abs(denom) < 1e-12) return false;
  const double t = (q.plane_d - q.normal.dot(o)) / denom;
  if (!(t > t_min && t <= t_max)) return false;
  const Eigen::Vector3d p = o + t * d;
  const Eigen::Vector3d rel = p - q.corner;
  const double s = q.dual_u.dot(rel);
  if (s < 0 || s > 1) return false;
  const double v = q.dual_v.dot(rel);
  if (v < 0 || v > 1) return false;
  hit->t = t;
  hit->id = q.id;
  hit->point_world = p;
  hit->normal_world = denom < 0 ? q.normal : Eigen::Vector3d(-q.normal);
  hit->uv_m = {s * q.len_u, v * q.len_v};
  hit->part = q.face;
  return true;
}

namespace {

// Ray / sphere: smallest root in (t_min, t_max].
bool sphere(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
            double t_min, double t_max, double* t_out) {
  const Eigen::Vector3d oc = o - c;
  const double b = oc.dot(d);
  const double cc = oc.squaredNorm() - r * r;
  const double disc = b * b - cc;
  if (disc < 0) return false;
  const double sq = std::sqrt(disc);
  double t = -b - sq;
  if (!(t > t_min)) t = -b + sq;
  if (!(t > t_min && t <= t_max)) return false;
  *t_out = t;
  return true;
}

// Ray / capsule (segment a-b, radius r), after Inigo Quilez's capIntersect.
bool capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, const Eigen::Vector3d& o,
             const Eigen::Vector3d& d, double t_min, double t_max, double* t_out) {
  const Eigen::Vector3d ba = b - a, oa = o - a;
  const double baba = ba.dot(ba), bard = ba.dot(d), baoa = ba.dot(oa), rdoa = d.dot(oa),
               oaoa = oa.dot(oa);
  const double aa = baba - bard * bard;
  const double bb = baba * rdoa - baoa * bard;
  const double cc = baba * oaoa - baoa * baoa - r * r * baba;
  const double h = bb * bb - aa * cc;
  if (aa > 1e-12 && h >= 0) {
    const double t = (-bb - std::sqrt(h)) / aa;
    const double y = baoa + t * bard;
    if (y > 0 && y < baba) {
      if (t > t_min && t <= t_max) {
        *t_out = t;
        return true;
      }
      if (t <= t_min) return false;  // origin inside or past: ignore (never happens for people)
      return false;
    }
  }
  // Caps.
  double best = t_max;
  bool found = false;
  double t;
  if (sphere(a, r, o, d, t_min, best, &t)) {
    best = t;
    found = true;
  }
  if (sphere(b, r, o, d, t_min, best, &t)) {
    best = t;
    found = true;
  }
  if (found) *t_out = best;
  return found;
}

bool ray_box(const Eigen::Vector3d& mn, const Eigen::Vector3d& mx, const Eigen::Vector3d& o,
             const Eigen::Vector3d& d, double t_min, double t_max) {
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-15) {
      if (o[i] < mn[i] || o[i] > mx[i]) return false;
      continue;
    }
    double t0 = (mn[i] - o[i]) / d[i], t1 = (mx[i] - o[i]) / d[i];
    if (t0 > t1) std::swap(t0, t1);
    t_min = std::max(t_min, t0);
    t_max = std::min(t_max, t1);
    if (t_min > t_max) return false;
  }
  return true;
}

}  // namespace

bool intersect_person(const PersonShape& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                      double t_min, double t_max, RayHit* hit) {
  if (!ray_box(p.box_min, p.box_max, o, d, t_min, t_max)) return false;
  double t_body = 0, t_head = 0;
  const bool body = capsule(p.seg_a, p.seg_b, p.body_r, o, d, t_min, t_max, &t_body);
  const bool head = sphere(p.head_c, p.head_r, o, d, t_min, body ? t_body : t_max, &t_head);
  if (!body && !head) return false;
  hit->id = kPersonIdBase + p.id;
  if (head) {
    hit->t = t_head;
    hit->point_world = o + t_head * d;
    hit->normal_world = (hit->point_world - p.head_c).normalized();
    hit->part = 2;
  } else {
    hit->t = t_body;
    hit->point_world = o + t_body * d;
    const Eigen::Vector3d ba = p.seg_b - p.seg_a;
    const double s = std::clamp((hit->point_world - p.seg_a).dot(ba) / ba.squaredNorm(), 0.0, 1.0);
    hit->normal_world = (hit->point_world - (p.seg_a + s * ba)).normalized();
    hit->part = hit->point_world.y() > p.hip_y ? 0 : 1;
  }
  hit->uv_m = {0, 0};
  return true;
}

bool cast(const Geometry& g, const Quad* board, const std::vector<PersonShape>* people,
          const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max,
          RayHit* hit) {
  bool found = false;
  double best = t_max;
  RayHit h;
  for (const Quad& q : g.quads) {
    if (intersect_quad(q, o, d, t_min, best, &h)) {
      best = h.t;
      *hit = h;
      found = true;
    }
  }
  if (board && intersect_quad(*board, o, d, t_min, best, &h)) {
    best = h.t;
    *hit = h;
    found = true;
  }
  if (people) {
    for (const auto& p : *people) {
      if (intersect_person(p, o, d, t_min, best, &h)) {
        best = h.t;
        *hit = h;
        found = true;
      }
    }
  }
  return found;
}

}  // namespace ldv::sim::detail
