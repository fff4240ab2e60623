// PTZ view rendering by CPU ray casting. The static background (surfaces, board) of a view is
// cast once and cached with its depth and ids; every frame then copies it, ray-casts the people
// only inside their projected boxes, draws the laser spot and adds seeded sensor noise from a
// pre-drawn table. So a still camera renders in a few milliseconds; a moving one re-casts.
#include "ldv/sim/render.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <random>

#include "ldv/geometry/focus_law.h"
#include "world_geometry.h"
#include "world_internal.h"
#if __has_include("ldv/sim/ldv_model.h")
#include "ldv/sim/ldv_model.h"
#define LDV_SIM_RENDER_HAS_LDV_MODEL 1
#endif

namespace ldv::sim {

namespace {

using detail::Quad;

std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
std::uint64_t combine(std::uint64_t h, std::uint64_t v) {
  return mix64(h ^ mix64(v + 0x632be5ULL));
}
double unit(std::uint64_t h) {
  return double(mix64(h) >> 11) * (1.0 / 9007199254740992.0);
}

// Value noise in [0, 1] on a unit lattice (smoothstep interpolation), two octaves.
double lattice(long i, long j, std::uint64_t salt) {
  return unit(combine(combine(salt, std::uint64_t(i)), std::uint64_t(j)));
}
double value_noise(double x, double y, std::uint64_t salt) {
  const double fx = std::floor(x), fy = std::floor(y);
  const long i = long(fx), j = long(fy);
  double u = x - fx, v = y - fy;
  u = u * u * (3 - 2 * u);
  v = v * v * (3 - 2 * v);
  const double a = lattice(i, j, salt), b = lattice(i + 1, j, salt), c = lattice(i, j + 1, salt),
               d = lattice(i + 1, j + 1, salt);
  return (a * (1 - u) + b * u) * (1 - v) + (c * (1 - u) + d * u) * v;
}
double fbm(double x, double y, std::uint64_t salt) {
  return 0.65 * value_noise(x, y, salt) +
         0.35 * value_noise(2.03 * x + 17.1, 2.03 * y + 3.7, salt + 1);
}

// Box-filtered checker (value in [0, 1]) for coordinates in squares and a filter width in
// squares: keeps calibration boards free of aliasing at any zoom.
double filtered_checker(double x, double y, double w) {
  w = std::max(w, 1e-4);
  auto tri = [](double p) {
    const double f = p * 0.5 - std::floor(p * 0.5);
    return std::abs(f - 0.5);
  };
  const double ix = 2.0 * (tri(x - 0.5 * w) - tri(x + 0.5 * w)) / w;
  const double iy = 2.0 * (tri(y - 0.5 * w) - tri(y + 0.5 * w)) / w;
  return 0.5 - 0.5 * ix * iy;
}

// Albedo of a surface at (u, v) metres; footprint_m is the size of one pixel on the surface.
Eigen::Vector3d surface_albedo(const SurfaceSpec& s, const Eigen::Vector2d& uv, int face,
                               double footprint_m) {
  const Material& m = s.material;
  if (m.texture == TextureKind::none || m.texture_strength <= 0) return m.color_rgb;
  const double sc = m.texture_scale_m;
  const std::uint64_t salt = combine(std::uint64_t(s.id) * 131 + std::uint64_t(face), 77);
  // Blend towards the texture's mean when a pixel covers a good part of a texture period.
  const double blur = std::clamp((footprint_m / sc - 0.25) / 0.75, 0.0, 1.0);
  double t = 0, mean = 0.5;
  Eigen::Vector3d base = m.color_rgb;
  switch (m.texture) {
    case TextureKind::brick: {
      const double bl = sc, bh = sc / 3.0, mortar = std::min(0.012, 0.12 * bh);
      const double row = std::floor(uv.y() / bh);
      const double off = (long(row) & 1) ? 0.5 * bl : 0.0;
      const double col = std::floor((uv.x() + off) / bl);
      const double fu = uv.x() + off - col * bl, fv = uv.y() - row * bh;
      const bool is_mortar = fu < mortar || fv < mortar;
      const double var = 0.9 + 0.2 * lattice(long(col), long(row), salt);
      mean = mortar / bh + mortar / bl;
      t = is_mortar ? 1.0 : 0.0;
      base = m.color_rgb * (blur > 0.99 ? 1.0 : var);
      break;
    }
    case TextureKind::wood: {
      const double warp = 1.6 * fbm(uv.x() * 2.0 / sc * 0.05, uv.y() * 0.6, salt);
      const double ring = 0.5 + 0.5 * std::sin(2 * geom::kPi * (uv.x() / sc + warp));
      t = std::pow(ring, 3.0) * (0.7 + 0.3 * value_noise(uv.x() * 40, uv.y() * 2, salt + 5));
      mean = 0.3;
      break;
    }
    case TextureKind::noise:
      t = fbm(uv.x() / sc, uv.y() / sc, salt);
      mean = 0.5;
      break;
    case TextureKind::checker:
      t = filtered_checker(uv.x() / sc, uv.y() / sc, footprint_m / sc);
      mean = 0.5;
      break;
    case TextureKind::none: break;
  }
  if (m.texture != TextureKind::checker) t = t + (mean - t) * blur;
  const double k = std::clamp(t * m.texture_strength, 0.0, 1.0);
  return base * (1 - k) + m.texture_color_rgb * k;
}

// Linear light to 8-bit with a display gamma.
struct GammaLut {
  std::array<std::uint8_t, 4097> v;
  GammaLut() {
    for (int i = 0; i <= 4096; ++i)
      v[i] = std::uint8_t(std::lround(255.0 * std::pow(i / 4096.0, 1 / 2.2)));
  }
  std::uint8_t operator()(double x) const {
    const int i = int(x * 4096.0 + 0.5);
    return v[std::clamp(i, 0, 4096)];
  }
};
const GammaLut& gamma_lut() {
  static const GammaLut lut;
  return lut;
}

}  // namespace

struct Renderer::Impl {
  std::shared_ptr<const World> world;
  const Scene* scene = nullptr;
  SpotRender spot;
  int width = 640, height = 480;
#ifdef LDV_SIM_RENDER_HAS_LDV_MODEL
  LevelModelParams ldv_params;
#endif

  // Camera-frame rays per pixel for one zoom.
  int rays_zoom = -1;
  std::vector<Eigen::Vector3d> rays_cam;
  // Cached background of one view.
  bool bg_valid = false;
  CameraView bg_view;
  std::uint64_t bg_version = 0;
  std::vector<Eigen::Vector3d> rays_world;
  cv::Mat bg;        // CV_8UC3
  cv::Mat bg_depth;  // CV_32F, ray parameter t (inf for sky)
  cv::Mat bg_ids;    // CV_32S
  // Sensor noise table (int8, sigma read_noise_dn), sampled at a per-frame offset.
  std::vector<std::int8_t> noise;

  Eigen::Vector3d shade_surface(const RayHit& h, const Eigen::Vector3d& dir, double footprint_m,
                                const std::optional<geom::Rigid3>& board) const {
    Eigen::Vector3d albedo;
    double specular = 0;
    if (h.id == kBoardId) {
      const geom::Rigid3 board_from_world = board->inverse();
      const Eigen::Vector3d pb = board_from_world * h.point_world;
      const BoardSpec& b = scene->board;
      double a = 0.92;
      if (pb.x() >= -b.square_m && pb.y() >= -b.square_m && pb.x() <= b.cols * b.square_m &&
          pb.y() <= b.rows * b.square_m)
        a = 0.06 + 0.86 * filtered_checker(pb.x() / b.square_m + 1.0, pb.y() / b.square_m + 1.0,
                                           footprint_m / b.square_m);
      albedo = Eigen::Vector3d::Constant(a);
    } else {
      const SurfaceSpec* s = scene->surface(h.id);
      albedo = s ? surface_albedo(*s, h.uv_m, h.part, footprint_m) : Eigen::Vector3d(0.5, 0.5, 0.5);
      specular = s ? s->material.specular : 0.0;
    }
    Eigen::Vector3d c = albedo * lighting(h.normal_world, dir);
    if (specular > 0) {
      // A mirror shows a blurred, brighter version of what is behind the viewer: approximate it
      // with a vertical gradient of the reflected direction.
      const Eigen::Vector3d r = dir - 2 * dir.dot(h.normal_world) * h.normal_world;
      const double g = 0.35 + 0.3 * std::clamp(-r.y(), -1.0, 1.0) +
                       0.1 * std::sin(12.0 * h.uv_m.x() + 5.0 * h.uv_m.y());
      c = c * (1 - specular) + Eigen::Vector3d(g * 0.95, g, g * 1.05) * specular;
    }
    return c;
  }

  double lighting(const Eigen::Vector3d& n, const Eigen::Vector3d& dir) const {
    const double sun = std::max(0.0, -n.dot(scene->light_direction_world));
    const double head = std::abs(n.dot(dir));
    return scene->ambient + (1 - scene->ambient) * (0.6 * sun + 0.4 * head);
  }

  Eigen::Vector3d shade_person(const detail::PersonShape& p, const RayHit& h,
                               const Eigen::Vector3d& dir) const {
    Eigen::Vector3d albedo;
    if (h.part == 2) {
      const Eigen::Vector3d n = h.normal_world;
      const bool hair = -n.y() > 0.35 || n.dot(p.facing) < -0.25;
      albedo = hair ? Eigen::Vector3d(0.18, 0.12, 0.08) : p.spec->skin_rgb;
    } else {
      albedo = h.part == 1 ? p.spec->shirt_rgb : p.spec->trousers_rgb;
    }
    return albedo * lighting(h.normal_world, dir);
  }

  void write_pixel(cv::Vec3b& px, const Eigen::Vector3d& rgb) const {
    const double g = scene->ptz.exposure_gain;
    px[0] = gamma_lut()(rgb.z() * g);
    px[1] = gamma_lut()(rgb.y() * g);
    px[2] = gamma_lut()(rgb.x() * g);
  }

  void ensure_rays(int zoom) {
    if (rays_zoom == zoom) return;
    const geom::Intrinsics k = world->intrinsics_at_zoom(zoom);
    // Undistortion is smooth: invert it exactly on an 8-pixel grid and interpolate bilinearly
    // between (error ~1e-3 px at the widest zoom), then normalise.
    constexpr int kStep = 8;
    const int gw = (width + kStep - 1) / kStep + 1, gh = (height + kStep - 1) / kStep + 1;
    std::vector<Eigen::Vector2d> grid(std::size_t(gw) * gh);
    for (int j = 0; j < gh; ++j)
      for (int i = 0; i < gw; ++i) {
        const Eigen::Vector3d r = geom::unproject(k, Eigen::Vector2d(i * kStep, j * kStep));
        grid[std::size_t(j) * gw + i] = r.head<2>() / r.z();
      }
    rays_cam.resize(std::size_t(width) * height);
    for (int y = 0; y < height; ++y) {
      const int j = y / kStep;
      const double fy = double(y - j * kStep) / kStep;
      for (int x = 0; x < width; ++x) {
        const int i = x / kStep;
        const double fx = double(x - i * kStep) / kStep;
        const Eigen::Vector2d& a = grid[std::size_t(j) * gw + i];
        const Eigen::Vector2d& b = grid[std::size_t(j) * gw + i + 1];
        const Eigen::Vector2d& c = grid[std::size_t(j + 1) * gw + i];
        const Eigen::Vector2d& d = grid[std::size_t(j + 1) * gw + i + 1];
        const Eigen::Vector2d xy =
            (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
        rays_cam[std::size_t(y) * width + x] = Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
      }
    }
    rays_zoom = zoom;
  }

  // Quads of one surface tested together: a box's six faces behind one bounding-box test.
  struct ViewGroup {
    std::size_t first = 0, count = 0;
    bool box = false;
    Eigen::Vector3d bmin, bmax;
  };

  // Nearest quad along o + t d (the view's origin), with the per-view numerators.
  static bool cast_background(const std::vector<ViewGroup>& groups, const std::vector<Quad>& quads,
                              const std::vector<double>& num, const Eigen::Vector3d& o,
                              const Eigen::Vector3d& d, RayHit* hit) {
    double best = 1e9;
    int best_q = -1;
    double best_s = 0, best_v = 0;
    const Eigen::Vector3d inv(1.0 / d.x(), 1.0 / d.y(), 1.0 / d.z());
    for (const ViewGroup& g : groups) {
      if (g.box) {
        double t0 = 1e-6, t1 = best;
        for (int k = 0; k < 3; ++k) {
          double a = (g.bmin[k] - o[k]) * inv[k], b = (g.bmax[k] - o[k]) * inv[k];
          if (a > b) std::swap(a, b);
          t0 = std::max(t0, a);
          t1 = std::min(t1, b);
        }
        if (!(t0 <= t1)) continue;
      }
      for (std::size_t q = g.first; q < g.first + g.count; ++q) {
        const Quad& qd = quads[q];
        const double denom = qd.normal.dot(d);
        if (std::abs(denom) < 1e-12) continue;
        const double t = num[q] / denom;
        if (!(t > 1e-6 && t < best)) continue;
        const Eigen::Vector3d rel = o + t * d - qd.corner;
        const double sv = qd.dual_u.dot(rel);
        if (sv < 0 || sv > 1) continue;
        const double vv = qd.dual_v.dot(rel);
        if (vv < 0 || vv > 1) continue;
        best = t;
        best_q = int(q);
        best_s = sv;
        best_v = vv;
      }
    }
    if (best_q < 0) return false;
    const Quad& qd = quads[std::size_t(best_q)];
    hit->t = best;
    hit->id = qd.id;
    hit->point_world = o + best * d;
    hit->normal_world = qd.normal.dot(d) < 0 ? qd.normal : Eigen::Vector3d(-qd.normal);
    hit->uv_m = {best_s * qd.len_u, best_v * qd.len_v};
    hit->part = qd.face;
    return true;
  }

  // Groups of the quads that may be seen in this view (outside the view frustum: dropped).
  std::vector<ViewGroup> visible_groups(const std::vector<Quad>& quads,
                                        const geom::Rigid3& w_from_c) {
    const Eigen::Vector3d o = w_from_c.translation;
    const std::size_t n = std::size_t(width) * height;
    const Eigen::Vector3d c[4] = {
        w_from_c.rotation * rays_cam[0], w_from_c.rotation * rays_cam[std::size_t(width) - 1],
        w_from_c.rotation * rays_cam[n - 1], w_from_c.rotation * rays_cam[n - std::size_t(width)]};
    const Eigen::Vector3d mid = w_from_c.rotation * Eigen::Vector3d::UnitZ();
    Eigen::Vector3d planes[4];
    for (int i = 0; i < 4; ++i) {
      planes[i] = c[i].cross(c[(i + 1) % 4]).normalized();
      if (planes[i].dot(mid) < 0) planes[i] = -planes[i];
    }
    std::vector<ViewGroup> out;
    for (std::size_t i = 0; i < quads.size();) {
      ViewGroup g;
      g.first = i;
      const SurfaceSpec* s = quads[i].surface;
      g.box = s && s->shape == ShapeKind::box && quads[i].face == 0 && i + 6 <= quads.size();
      g.count = g.box ? 6 : 1;
      g.bmin = Eigen::Vector3d::Constant(1e300);
      g.bmax = Eigen::Vector3d::Constant(-1e300);
      for (std::size_t q = i; q < i + g.count; ++q)
        for (const Eigen::Vector3d& p :
             {quads[q].corner, Eigen::Vector3d(quads[q].corner + quads[q].edge_u),
              Eigen::Vector3d(quads[q].corner + quads[q].edge_v),
              Eigen::Vector3d(quads[q].corner + quads[q].edge_u + quads[q].edge_v)}) {
          g.bmin = g.bmin.cwiseMin(p);
          g.bmax = g.bmax.cwiseMax(p);
        }
      i += g.count;
      const Eigen::Vector3d center = 0.5 * (g.bmin + g.bmax);
      const double radius = 0.5 * (g.bmax - g.bmin).norm();
      const double margin = radius + 0.02 * (center - o).norm() + 1e-3;
      bool inside = true;
      for (const auto& pl : planes)
        if (pl.dot(center - o) < -margin) inside = false;
      if (inside) out.push_back(g);
    }
    return out;
  }

  void ensure_background(const CameraView& view) {
    const std::uint64_t version = world->static_version();
    if (bg_valid && bg_version == version && bg_view.pan_rad == view.pan_rad &&
        bg_view.tilt_rad == view.tilt_rad && bg_view.zoom_position == view.zoom_position)
      return;
    ensure_rays(view.zoom_position);
    const geom::Rigid3 w_from_c = world->world_from_camera(view.pan_rad, view.tilt_rad);
    const Eigen::Vector3d o = w_from_c.translation;
    const double f = world->focal_px_at_zoom(view.zoom_position);
    const auto board = world->board_pose();
    std::optional<Quad> bq;
    if (board) bq = detail::board_quad(scene->board, *board);
    const detail::Geometry& g = world->internals().geometry;
    // Per view, the ray origin is fixed: precompute each plane's numerator (d - n . o).
    std::vector<Quad> quads = g.quads;
    if (bq) quads.push_back(*bq);
    std::vector<double> num(quads.size());
    for (std::size_t q = 0; q < quads.size(); ++q)
      num[q] = quads[q].plane_d - quads[q].normal.dot(o);
    const std::vector<ViewGroup> groups = visible_groups(quads, w_from_c);
    rays_world.resize(rays_cam.size());
    bg.create(height, width, CV_8UC3);
    bg_depth.create(height, width, CV_32F);
    bg_ids.create(height, width, CV_32S);
    Eigen::Vector3d sky = scene->sky_rgb;
    for (int y = 0; y < height; ++y) {
      cv::Vec3b* row = bg.ptr<cv::Vec3b>(y);
      float* drow = bg_depth.ptr<float>(y);
      int* irow = bg_ids.ptr<int>(y);
      for (int x = 0; x < width; ++x) {
        const std::size_t i = std::size_t(y) * width + x;
        const Eigen::Vector3d d = w_from_c.rotation * rays_cam[i];
        rays_world[i] = d;
        RayHit h;
        if (!cast_background(groups, quads, num, o, d, &h)) {
          write_pixel(row[x], sky);
          drow[x] = std::numeric_limits<float>::infinity();
          irow[x] = kNoSurface;
          continue;
        }
        // One pixel covers t / f metres (more at grazing incidence).
        const double cosi = std::max(0.05, std::abs(h.normal_world.dot(d)));
        const double footprint = h.t / (f * rays_cam[i].z()) / cosi;
        write_pixel(row[x], shade_surface(h, d, footprint, board));
        drow[x] = float(h.t);
        irow[x] = h.id;
      }
    }
    bg_valid = true;
    bg_view = view;
    bg_version = version;
  }

  // Draws people over `img` (and their ids over `ids` if given) using the cached background.
  void draw_people(const CameraView& view, cv::Mat* img, cv::Mat* ids) const {
    const auto states = world->people_at(view.time_s);
    auto shapes = detail::person_shapes(*scene, states);
    const geom::Rigid3 w_from_c = world->world_from_camera(view.pan_rad, view.tilt_rad);
    const Eigen::Vector3d o = w_from_c.translation;
    // Far to near, so that a nearer person overwrites a farther one (painter's order).
    std::sort(shapes.begin(), shapes.end(), [&](const auto& a, const auto& b) {
      return (a.head_c - o).squaredNorm() > (b.head_c - o).squaredNorm();
    });
    for (const auto& p : shapes) {
      // Image box of the person's world box.
      double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
      bool all_front = true;
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d corner((c & 1) ? p.box_max.x() : p.box_min.x(),
                                     (c & 2) ? p.box_max.y() : p.box_min.y(),
                                     (c & 4) ? p.box_max.z() : p.box_min.z());
        const auto px = world->project(view, corner);
        if (!px) {
          all_front = false;
          break;
        }
        x0 = std::min(x0, px->x());
        x1 = std::max(x1, px->x());
        y0 = std::min(y0, px->y());
        y1 = std::max(y1, px->y());
      }
      int bx0 = 0, by0 = 0, bx1 = width - 1, by1 = height - 1;
      if (all_front) {
        // Distortion can bend the box's edges: a margin of a few pixels covers it.
        const double m = 3.0 + 0.02 * std::max(x1 - x0, y1 - y0);
        bx0 = std::max(0, int(std::floor(x0 - m)));
        by0 = std::max(0, int(std::floor(y0 - m)));
        bx1 = std::min(width - 1, int(std::ceil(x1 + m)));
        by1 = std::min(height - 1, int(std::ceil(y1 + m)));
      }
      for (int y = by0; y <= by1; ++y) {
        const float* drow = bg_depth.ptr<float>(y);
        for (int x = bx0; x <= bx1; ++x) {
          const std::size_t i = std::size_t(y) * width + x;
          const Eigen::Vector3d& d = rays_world[i];
          RayHit h;
          const double t_max = std::isfinite(drow[x]) ? double(drow[x]) : 1e9;
          if (!detail::intersect_person(p, o, d, 1e-6, t_max, &h)) continue;
          if (img) write_pixel(img->at<cv::Vec3b>(y, x), shade_person(p, h, d));
          if (ids) ids->at<int>(y, x) = h.id;
        }
      }
    }
  }

  void draw_spot(const CameraView& view, const RenderOptions& options, cv::Mat& img) {
    spot = SpotRender{};
    if (!options.draw_spot) return;
    const BeamState beam = options.beam ? *options.beam : world->beam_state_at(view.time_s);
    if (!beam.laser_on) return;
    const BeamHit hit = world->trace_beam(beam.ptu.pan_rad, beam.ptu.tilt_rad, view.time_s);
    spot.hit = hit;
    if (!hit.hit) return;
    const auto px = world->project(view, hit.point_world);
    if (!px) return;
    spot.pixel = *px;
    const geom::Rigid3 w_from_c = world->world_from_camera(view.pan_rad, view.tilt_rad);
    const Eigen::Vector3d p_cam = w_from_c.inverse() * hit.point_world;
    const double range = (hit.point_world - w_from_c.translation).norm();
    spot.visible = world->line_of_sight(w_from_c.translation, hit.point_world, view.time_s,
                                        2e-3 + 2e-4 * range);
    if (!spot.visible) return;
    const double f = world->focal_px_at_zoom(view.zoom_position);
#ifdef LDV_SIM_RENDER_HAS_LDV_MODEL
    const double best = true_best_focus_step(hit.distance_m, ldv_params.focus_table);
    spot.spot_diameter_m = spot_diameter_m(hit.distance_m, beam.focus_step - best, ldv_params);
#else
    const double best = geom::FocusLaw{}.step_for_distance(hit.distance_m);
    const double x = (beam.focus_step - best) / 10.0;
    spot.spot_diameter_m =
        2 * 633e-9 * hit.distance_m / (geom::kPi * 0.004) * std::sqrt(1 + 3 * x * x);
#endif
    // Image of the spot: its geometric size plus the lens blur, with the energy the camera
    // collects. Photometry: the surface scatters the beam's power P (diffusely, reflectance
    // rho); the lens of aperture D = f / N at range z collects a fraction ~ (D / z)^2 of it,
    // so the spot's image holds E_spot ~ rho P (f / (N z))^2. The same lens images the ambient
    // lit scene at an irradiance ~ rho E_amb / N^2 per unit image area, and the camera's
    // exposure (auto exposure; here the fixed grey scale of the background, drawn the same at
    // every zoom) maps that to a fixed grey level. In grey levels x pixels the spot therefore
    // carries kEnergy (f / z)^2 with kEnergy = 255 P / E_amb (E_amb: the ambient irradiance
    // that shows a white surface at full scale): the f-number cancels, and a PTZ lens whose
    // f-number rises with zoom dims the spot and the background alike. (Session 1 also dimmed
    // the spot alone by (f_wide / f)^1.15, up to 48x at full zoom; that made the spot's
    // contrast fall with zoom, which a real camera does not show.) The peak grey level is
    // E_spot / w^2: once the spot is resolved (w_geom > blur) it no longer depends on zoom or
    // range except through the beam's own diameter (the laser irradiance on the surface).
    // Scale check: a 1 mW HeNe beam on a wall lit at ~300 lux (~1.2 W/m^2 visible) puts as
    // much light in the spot as 8e-4 m^2 of the lit wall (kEnergy ~ 0.2); at f = 938 px and
    // z = 30 m one pixel sees 1.0e-3 m^2, so the spot holds ~0.8 of a white pixel, ~200 grey
    // levels x px, against kEnergy's 0.113 x (938 / 30)^2 = 110 (a dimmer beam or more light).
    // A focused spot at 30 m peaks near 90 grey levels at wide zoom (as before), near 20 at
    // 172 m and f = 2500 px (the lab's back wall), and saturates its core at long zoom (the
    // sensor knee below keeps the profile monotone and symmetric). Retro tape returns ~3x.
    // Left out: the surface's own 633 nm reflectance (the spot assumes a mid-grey diffuse
    // surface, like the level model's per-surface q) and the camera's gamma (the spot adds in
    // grey levels).
    constexpr double kBlurPx = 1.1;
    constexpr double kEnergy = 0.113;
    const double scale = f / std::max(p_cam.z(), 1e-6);
    const double w_geom = 0.5 * spot.spot_diameter_m * scale;
    const double w = std::sqrt(w_geom * w_geom + kBlurPx * kBlurPx);
    const double reflect = hit.optics.retro_reflective ? 3.0 : 1.0;
    const double energy = kEnergy * scale * scale * reflect;  // peak * w^2
    spot.radius_px = w;
    spot.peak = energy / (w * w);
    spot.drawn = true;

    struct Blob {
      double x, y, w2, amp;
    };
    std::vector<Blob> blobs;
    if (options.speckle) {
      // A new speckle realisation when the spot moves by about its diameter or the focus (spot
      // size) changes: seeded by the quantised hit point and focus step.
      const double cell = std::max(spot.spot_diameter_m, 1e-4);
      std::uint64_t h =
          combine(world->seed(), std::uint64_t(hit.surface_id + 7 * hit.person_id + 11));
      for (int i = 0; i < 3; ++i)
        h = combine(h, std::uint64_t(std::int64_t(std::floor(hit.point_world[i] / cell))));
      h = combine(h, std::uint64_t(std::int64_t(std::floor(beam.focus_step / 15.0))));
      const int n = 6 + int(unit(combine(h, 99)) * 5);
      const double wb = std::max(0.7, 0.2 * w);  // blobs about a fifth of the spot
      std::vector<double> a(static_cast<std::size_t>(n));
      double sum = 0;
      for (int i = 0; i < n; ++i) {
        a[std::size_t(i)] = -std::log(1.0 - 0.999 * unit(combine(h, 200 + std::uint64_t(i))));
        sum += a[std::size_t(i)];
      }
      for (int i = 0; i < n; ++i) {
        const double r = w * std::sqrt(unit(combine(h, 300 + std::uint64_t(i))));
        const double th = 2 * geom::kPi * unit(combine(h, 400 + std::uint64_t(i)));
        // 75 % of the energy in the blobs, the rest in a dim envelope.
        const double amp = 0.75 * energy * a[std::size_t(i)] / sum / (wb * wb);
        blobs.push_back({px->x() + r * std::cos(th), px->y() + r * std::sin(th), wb * wb, amp});
      }
    }
    const double env_amp = options.speckle ? 0.25 * spot.peak : spot.peak;
    // Extent: where the brightest part falls below half a grey level.
    const double amp_max = std::max(spot.peak, blobs.empty() ? 0.0 : blobs.front().amp * 4);
    const double reach = w * std::sqrt(0.5 * std::log(std::max(2.0, 2.0 * amp_max))) + 2.0;
    const int x0 = std::max(0, int(std::floor(px->x() - reach)));
    const int x1 = std::min(width - 1, int(std::ceil(px->x() + reach)));
    const int y0 = std::max(0, int(std::floor(px->y() - reach)));
    const int y1 = std::min(height - 1, int(std::ceil(px->y() + reach)));
    const double inv_w2 = 1.0 / (w * w);
    for (int y = y0; y <= y1; ++y) {
      cv::Vec3b* row = img.ptr<cv::Vec3b>(y);
      for (int x = x0; x <= x1; ++x) {
        const double dx = x - px->x(), dy = y - px->y();
        double v = env_amp * std::exp(-2.0 * (dx * dx + dy * dy) * inv_w2);
        for (const Blob& b : blobs) {
          const double bx = x - b.x, by = y - b.y;
          v += b.amp * std::exp(-2.0 * (bx * bx + by * by) / b.w2);
        }
        if (v < 0.02) continue;
        // The sensor's knee: linear up to 150 grey levels, then rolling off towards 255, so the
        // brightest speckle blobs stay distinct instead of clipping flat (monotone: maxima and
        // the spot's symmetry are kept).
        if (v > 150.0) v = 150.0 + 140.0 * (1.0 - std::exp(-(v - 150.0) / 140.0));
        // Red; a saturated core turns whitish as green and blue fill up too.
        row[x][2] = cv::saturate_cast<std::uint8_t>(row[x][2] + v);
        const double gb = 0.18 * v;
        row[x][1] = cv::saturate_cast<std::uint8_t>(row[x][1] + gb);
        row[x][0] = cv::saturate_cast<std::uint8_t>(row[x][0] + gb);
      }
    }
  }

  void add_noise(cv::Mat& img, std::uint64_t frame_index) {
    const double sigma = scene->ptz.read_noise_dn;
    if (sigma <= 0) return;
    const std::size_t n = std::size_t(width) * height * 3;
    if (noise.empty()) {
      noise.resize(2 * n);
      std::mt19937_64 rng(combine(world->seed(), 0x5e4501));
      std::normal_distribution<double> g(0.0, sigma);
      for (auto& v : noise) v = std::int8_t(std::clamp(std::lround(g(rng)), -127L, 127L));
    }
    const std::size_t off = std::size_t(mix64(combine(world->seed(), frame_index)) % n);
    const std::int8_t* src = noise.data() + off;
    for (int y = 0; y < height; ++y) {
      std::uint8_t* row = img.ptr<std::uint8_t>(y);
      const std::int8_t* nz = src + std::size_t(y) * width * 3;
      for (int x = 0; x < width * 3; ++x) {
        const int v = int(row[x]) + nz[x];
        row[x] = std::uint8_t(v < 0 ? 0 : (v > 255 ? 255 : v));
      }
    }
  }
};

Renderer::Renderer(std::shared_ptr<const World> world) : impl_(std::make_unique<Impl>()) {
  impl_->world = std::move(world);
  impl_->scene = &impl_->world->scene();
  impl_->width = impl_->scene->ptz.width_px;
  impl_->height = impl_->scene->ptz.height_px;
#ifdef LDV_SIM_RENDER_HAS_LDV_MODEL
  impl_->ldv_params = LevelModelParams::from_scene(*impl_->scene);
#endif
}
Renderer::~Renderer() = default;

cv::Mat Renderer::render(const CameraView& view, const RenderOptions& options) {
  impl_->ensure_background(view);
  cv::Mat img = impl_->bg.clone();
  if (options.draw_people) impl_->draw_people(view, &img, nullptr);
  impl_->draw_spot(view, options, img);
  if (options.noise) impl_->add_noise(img, options.frame_index);
  return img;
}

const SpotRender& Renderer::last_spot() const {
  return impl_->spot;
}

cv::Mat Renderer::surface_id_map(const CameraView& view, bool include_people) {
  impl_->ensure_background(view);
  cv::Mat ids = impl_->bg_ids.clone();
  if (include_people) impl_->draw_people(view, nullptr, &ids);
  return ids;
}

cv::Mat render_frame(std::shared_ptr<const World> world, const CameraView& view,
                     const RenderOptions& options) {
  Renderer r(std::move(world));
  return r.render(view, options);
}

namespace {

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

}  // namespace

double measure_render_fps(std::shared_ptr<const World> world, int frames, bool moving_camera) {
  Renderer r(world);
  CameraView view = world->camera_view();
  RenderOptions o;
  (void)r.render(view, o);
  // CPU time of this thread: one core, whatever else the machine is running.
  const double t0 = thread_cpu_s();
  for (int i = 0; i < frames; ++i) {
    view.time_s += world->scene().ptz.frame_period_s;
    if (moving_camera) view.pan_rad += 1e-3;  // every frame re-casts the background
    o.frame_index = std::uint64_t(i + 1);
    (void)r.render(view, o);
  }
  const double dt = thread_cpu_s() - t0;
  return frames / std::max(dt, 1e-9);
}

}  // namespace ldv::sim
