#include "ldv/geometry/camera_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ldv::geom {

std::optional<Eigen::Vector2d> project(const Intrinsics& k, const Eigen::Vector3d& p) {
  if (!(p.z() > 1e-12)) return std::nullopt;
  const double x = p.x() / p.z(), y = p.y() / p.z();
  const double r2 = x * x + y * y;
  const double g = 1.0 + k.k1 * r2 + k.k2 * r2 * r2;
  return Eigen::Vector2d(k.fx_px * x * g + k.cx_px, k.fy_px * y * g + k.cy_px);
}

Eigen::Vector3d unproject(const Intrinsics& k, const Eigen::Vector2d& pixel) {
  const double xd = (pixel.x() - k.cx_px) / k.fx_px, yd = (pixel.y() - k.cy_px) / k.fy_px;
  double x = xd, y = yd;
  if (k.k1 != 0.0 || k.k2 != 0.0) {
    // Fixed-point inversion of the radial model; converges in a few steps for the small
    // distortions of a PTZ lens.
    for (int i = 0; i < 20; ++i) {
      const double r2 = x * x + y * y;
      const double g = 1.0 + k.k1 * r2 + k.k2 * r2 * r2;
      x = xd / g;
      y = yd / g;
    }
  }
  return Eigen::Vector3d(x, y, 1.0).normalized();
}

bool in_image(const Intrinsics& k, const Eigen::Vector2d& p, double margin_px) {
  return p.x() >= -0.5 + margin_px && p.y() >= -0.5 + margin_px &&
         p.x() <= k.width_px - 0.5 - margin_px && p.y() <= k.height_px - 0.5 - margin_px;
}

ZoomIntrinsicsTable::ZoomIntrinsicsTable(std::vector<ZoomIntrinsics> entries) {
  for (const auto& e : entries) add(e);
}

void ZoomIntrinsicsTable::add(const ZoomIntrinsics& entry) {
  if (!(entry.intrinsics.fx_px > 0.0) || !(entry.intrinsics.fy_px > 0.0)) {
    throw std::invalid_argument("ZoomIntrinsicsTable: focal lengths must be positive at zoom " +
                                std::to_string(entry.zoom_position));
  }
  auto it = std::lower_bound(entries_.begin(), entries_.end(), entry.zoom_position,
                             [](const ZoomIntrinsics& a, int z) { return a.zoom_position < z; });
  if (it != entries_.end() && it->zoom_position == entry.zoom_position) {
    *it = entry;
  } else {
    entries_.insert(it, entry);
  }
}

Intrinsics ZoomIntrinsicsTable::at(int zoom_position) const {
  if (entries_.empty()) throw std::logic_error("ZoomIntrinsicsTable::at: table is empty");
  if (zoom_position <= entries_.front().zoom_position) return entries_.front().intrinsics;
  if (zoom_position >= entries_.back().zoom_position) return entries_.back().intrinsics;
  auto hi = std::lower_bound(entries_.begin(), entries_.end(), zoom_position,
                             [](const ZoomIntrinsics& a, int z) { return a.zoom_position < z; });
  if (hi->zoom_position == zoom_position) return hi->intrinsics;
  auto lo = hi - 1;
  const double t =
      double(zoom_position - lo->zoom_position) / double(hi->zoom_position - lo->zoom_position);
  const Intrinsics& a = lo->intrinsics;
  const Intrinsics& b = hi->intrinsics;
  auto lerp = [t](double u, double v) { return u + t * (v - u); };
  auto log_lerp = [t](double u, double v) {
    return std::exp(std::log(u) + t * (std::log(v) - std::log(u)));
  };
  Intrinsics k = a;
  k.fx_px = log_lerp(a.fx_px, b.fx_px);
  k.fy_px = log_lerp(a.fy_px, b.fy_px);
  k.cx_px = lerp(a.cx_px, b.cx_px);
  k.cy_px = lerp(a.cy_px, b.cy_px);
  k.k1 = lerp(a.k1, b.k1);
  k.k2 = lerp(a.k2, b.k2);
  return k;
}

}  // namespace ldv::geom
