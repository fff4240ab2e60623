#include "ldv/vision/segmentation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <opencv2/core/hal/intrin.hpp>
#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define LDV_VISION_AVX2_KERNEL 1
#else
#define LDV_VISION_AVX2_KERNEL 0
#endif
#include <opencv2/imgproc.hpp>
#include <unordered_map>
#include <unordered_set>

namespace ldv::vision {
namespace {

struct DisjointSet {
  std::vector<int> parent;
  explicit DisjointSet(int n) : parent(static_cast<std::size_t>(n)) {
    std::iota(parent.begin(), parent.end(), 0);
  }
  int find(int a) {
    while (parent[static_cast<std::size_t>(a)] != a) {
      parent[static_cast<std::size_t>(a)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
      a = parent[static_cast<std::size_t>(a)];
    }
    return a;
  }
  // Returns the surviving root.
  int unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return a;
    if (a > b) std::swap(a, b);
    parent[static_cast<std::size_t>(b)] = a;
    return a;
  }
};

// Connected regions of 4-neighbours for which same(y0, x0, y1, x1) holds.
template <typename Same>
cv::Mat label_connected(cv::Size size, Same same) {
  const int w = size.width, h = size.height;
  DisjointSet ds(w * h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (x + 1 < w && same(y, x, y, x + 1)) ds.unite(y * w + x, y * w + x + 1);
      if (y + 1 < h && same(y, x, y + 1, x)) ds.unite(y * w + x, (y + 1) * w + x);
    }
  }
  cv::Mat labels(size, CV_32S);
  for (int y = 0; y < h; ++y) {
    int* l = labels.ptr<int>(y);
    for (int x = 0; x < w; ++x) l[x] = ds.find(y * w + x);
  }
  relabel_compact(labels);
  return labels;
}

// Merges every region smaller than min_area into the adjacent region of the closest mean colour.
// `colour` is CV_32FC3 of the same size as labels (compact ids).
void merge_small_regions(cv::Mat& labels, const cv::Mat& colour, int min_area) {
  double max_id = 0.0;
  cv::minMaxLoc(labels, nullptr, &max_id);
  const int n = static_cast<int>(max_id) + 1;
  std::vector<int> area(static_cast<std::size_t>(n), 0);
  std::vector<cv::Vec3d> sum(static_cast<std::size_t>(n), cv::Vec3d(0, 0, 0));
  std::unordered_set<std::uint64_t> edges;
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const int* below = y + 1 < labels.rows ? labels.ptr<int>(y + 1) : nullptr;
    const cv::Vec3f* c = colour.ptr<cv::Vec3f>(y);
    for (int x = 0; x < labels.cols; ++x) {
      const auto id = static_cast<std::size_t>(l[x]);
      ++area[id];
      sum[id] += cv::Vec3d(c[x][0], c[x][1], c[x][2]);
      auto add = [&](int other) {
        if (other == l[x]) return;
        const auto a = static_cast<std::uint64_t>(std::min(other, l[x]));
        const auto b = static_cast<std::uint64_t>(std::max(other, l[x]));
        edges.insert((a << 32) | b);
      };
      if (x + 1 < labels.cols) add(l[x + 1]);
      if (below) add(below[x]);
    }
  }
  std::vector<std::vector<int>> nbrs(static_cast<std::size_t>(n));
  for (std::uint64_t e : edges) {
    const int a = static_cast<int>(e >> 32), b = static_cast<int>(e & 0xffffffffu);
    nbrs[static_cast<std::size_t>(a)].push_back(b);
    nbrs[static_cast<std::size_t>(b)].push_back(a);
  }
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return area[static_cast<std::size_t>(a)] < area[static_cast<std::size_t>(b)];
  });
  DisjointSet ds(n);
  for (int pass = 0; pass < 3; ++pass) {
    bool changed = false;
    for (int r : order) {
      const int root = ds.find(r);
      const auto ri = static_cast<std::size_t>(root);
      if (area[ri] >= min_area) continue;
      const cv::Vec3d mean = sum[ri] / std::max(area[ri], 1);
      int best = -1;
      double best_d = 0.0;
      for (int nb : nbrs[static_cast<std::size_t>(r)]) {
        const int other = ds.find(nb);
        if (other == root) continue;
        const auto oi = static_cast<std::size_t>(other);
        const cv::Vec3d d = sum[oi] / std::max(area[oi], 1) - mean;
        const double dist = d.dot(d);
        if (best < 0 || dist < best_d) {
          best = other;
          best_d = dist;
        }
      }
      if (best < 0) continue;
      const int merged = ds.unite(root, best);
      const int gone = merged == root ? best : root;
      area[static_cast<std::size_t>(merged)] += area[static_cast<std::size_t>(gone)];
      sum[static_cast<std::size_t>(merged)] += sum[static_cast<std::size_t>(gone)];
      // Keep the neighbour list reachable from the survivor.
      auto& dst = nbrs[static_cast<std::size_t>(merged)];
      const auto& src = nbrs[static_cast<std::size_t>(gone)];
      dst.insert(dst.end(), src.begin(), src.end());
      if (merged != r) {
        const auto& own = nbrs[static_cast<std::size_t>(r)];
        dst.insert(dst.end(), own.begin(), own.end());
      }
      changed = true;
    }
    if (!changed) break;
  }
  for (int y = 0; y < labels.rows; ++y) {
    int* l = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x) l[x] = ds.find(l[x]);
  }
  relabel_compact(labels);
}

// 8-bit OpenCV Lab (L*255/100, a+128, b+128) to CIE units.
inline cv::Vec3f lab_from_8u(const cv::Vec3b& v) {
  return {v[0] * (100.0f / 255.0f), static_cast<float>(v[1]) - 128.0f,
          static_cast<float>(v[2]) - 128.0f};
}

cv::Mat lab_float(const cv::Mat& bgr) {
  cv::Mat lab8;
  cv::cvtColor(bgr, lab8, cv::COLOR_BGR2Lab);
  cv::Mat out(bgr.size(), CV_32FC3);
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* in = lab8.ptr<cv::Vec3b>(y);
    cv::Vec3f* o = out.ptr<cv::Vec3f>(y);
    for (int x = 0; x < bgr.cols; ++x) o[x] = lab_from_8u(in[x]);
  }
  return out;
}

// Flat-kernel sums over one mean-shift window: the pixels of rows y0..y1, columns x0..x1 whose
// colour lies within the colour radius of c (count, position sums, colour sums).
struct WindowSums {
  float n = 0.f, sx = 0.f, sy = 0.f, s0 = 0.f, s1 = 0.f, s2 = 0.f;
};
// Planar Lab image: plane[c][y * stride + x], each row padded on the right by at least 8 floats
// so a full vector load from any column stays inside the buffer.
struct LabPlanes {
  const float* plane[3];
  std::size_t stride;
};
using WindowKernel = WindowSums (*)(const LabPlanes&, int x0, int x1, int y0, int y1,
                                    const float c[3], float hr2);

// Four pixels at a time with OpenCV's 128-bit universal intrinsics (SSE2 / NEON: the baseline of
// every build); lanes past the window's right edge are masked off.
WindowSums window_sums_128(const LabPlanes& lab, int x0, int x1, int y0, int y1, const float c[3],
                           float hr2) {
  WindowSums w;
#if CV_SIMD128
  const cv::v_float32x4 v_hr2 = cv::v_setall_f32(hr2), v_one = cv::v_setall_f32(1.0f),
                        v_zero = cv::v_setzero_f32(), v_iota(0.0f, 1.0f, 2.0f, 3.0f);
  const cv::v_float32x4 v_c0 = cv::v_setall_f32(c[0]), v_c1 = cv::v_setall_f32(c[1]),
                        v_c2 = cv::v_setall_f32(c[2]),
                        v_x1 = cv::v_setall_f32(static_cast<float>(x1));
  cv::v_float32x4 a_n = v_zero, a_x = v_zero, a_y = v_zero, a0 = v_zero, a1 = v_zero, a2 = v_zero;
  for (int qy = y0; qy <= y1; ++qy) {
    const std::size_t row = static_cast<std::size_t>(qy) * lab.stride;
    const cv::v_float32x4 v_qy = cv::v_setall_f32(static_cast<float>(qy));
    for (int qx = x0; qx <= x1; qx += 4) {
      const cv::v_float32x4 q0 = cv::v_load(lab.plane[0] + row + qx);
      const cv::v_float32x4 q1 = cv::v_load(lab.plane[1] + row + qx);
      const cv::v_float32x4 q2 = cv::v_load(lab.plane[2] + row + qx);
      const cv::v_float32x4 d0 = q0 - v_c0, d1 = q1 - v_c1, d2 = q2 - v_c2;
      const cv::v_float32x4 lane = v_iota + cv::v_setall_f32(static_cast<float>(qx));
      const cv::v_float32x4 in =
          cv::v_select((d0 * d0 + d1 * d1 + d2 * d2 <= v_hr2) & (lane <= v_x1), v_one, v_zero);
      a_n += in;
      a_x += in * lane;
      a_y += in * v_qy;
      a0 += in * q0;
      a1 += in * q1;
      a2 += in * q2;
    }
  }
  w.n = cv::v_reduce_sum(a_n);
  w.sx = cv::v_reduce_sum(a_x);
  w.sy = cv::v_reduce_sum(a_y);
  w.s0 = cv::v_reduce_sum(a0);
  w.s1 = cv::v_reduce_sum(a1);
  w.s2 = cv::v_reduce_sum(a2);
#else
  for (int qy = y0; qy <= y1; ++qy) {
    const std::size_t row = static_cast<std::size_t>(qy) * lab.stride;
    for (int qx = x0; qx <= x1; ++qx) {
      const float q0 = lab.plane[0][row + qx], q1 = lab.plane[1][row + qx],
                  q2 = lab.plane[2][row + qx];
      const float d0 = q0 - c[0], d1 = q1 - c[1], d2 = q2 - c[2];
      const float in = d0 * d0 + d1 * d1 + d2 * d2 <= hr2 ? 1.f : 0.f;
      w.n += in;
      w.sx += in * static_cast<float>(qx);
      w.sy += in * static_cast<float>(qy);
      w.s0 += in * q0;
      w.s1 += in * q1;
      w.s2 += in * q2;
    }
  }
#endif
  return w;
}

#if LDV_VISION_AVX2_KERNEL
__attribute__((target("avx2"))) inline float hsum256(__m256 v) {
  __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  s = _mm_add_ps(s, _mm_movehl_ps(s, s));
  s = _mm_add_ss(s, _mm_shuffle_ps(s, s, 0x55));
  return _mm_cvtss_f32(s);
}

// Eight pixels at a time (AVX2, chosen at run time when the CPU has it): a 7-pixel window row
// (spatial radius 3) is one vector instead of two.
__attribute__((target("avx2"))) WindowSums window_sums_avx2(const LabPlanes& lab, int x0, int x1,
                                                            int y0, int y1, const float c[3],
                                                            float hr2) {
  const __m256 v_hr2 = _mm256_set1_ps(hr2), v_one = _mm256_set1_ps(1.0f);
  const __m256 v_iota = _mm256_setr_ps(0.f, 1.f, 2.f, 3.f, 4.f, 5.f, 6.f, 7.f);
  const __m256 v_c0 = _mm256_set1_ps(c[0]), v_c1 = _mm256_set1_ps(c[1]),
               v_c2 = _mm256_set1_ps(c[2]), v_x1 = _mm256_set1_ps(static_cast<float>(x1));
  __m256 a_n = _mm256_setzero_ps(), a_x = a_n, a_y = a_n, a0 = a_n, a1 = a_n, a2 = a_n;
  for (int qy = y0; qy <= y1; ++qy) {
    const std::size_t row = static_cast<std::size_t>(qy) * lab.stride;
    const __m256 v_qy = _mm256_set1_ps(static_cast<float>(qy));
    for (int qx = x0; qx <= x1; qx += 8) {
      const __m256 q0 = _mm256_loadu_ps(lab.plane[0] + row + qx);
      const __m256 q1 = _mm256_loadu_ps(lab.plane[1] + row + qx);
      const __m256 q2 = _mm256_loadu_ps(lab.plane[2] + row + qx);
      const __m256 d0 = _mm256_sub_ps(q0, v_c0), d1 = _mm256_sub_ps(q1, v_c1),
                   d2 = _mm256_sub_ps(q2, v_c2);
      const __m256 dist = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(d0, d0), _mm256_mul_ps(d1, d1)),
                                        _mm256_mul_ps(d2, d2));
      const __m256 lane = _mm256_add_ps(v_iota, _mm256_set1_ps(static_cast<float>(qx)));
      const __m256 inside = _mm256_and_ps(_mm256_cmp_ps(dist, v_hr2, _CMP_LE_OQ),
                                          _mm256_cmp_ps(lane, v_x1, _CMP_LE_OQ));
      const __m256 in = _mm256_and_ps(inside, v_one);
      a_n = _mm256_add_ps(a_n, in);
      a_x = _mm256_add_ps(a_x, _mm256_mul_ps(in, lane));
      a_y = _mm256_add_ps(a_y, _mm256_mul_ps(in, v_qy));
      a0 = _mm256_add_ps(a0, _mm256_mul_ps(in, q0));
      a1 = _mm256_add_ps(a1, _mm256_mul_ps(in, q1));
      a2 = _mm256_add_ps(a2, _mm256_mul_ps(in, q2));
    }
  }
  WindowSums w;
  w.n = hsum256(a_n);
  w.sx = hsum256(a_x);
  w.sy = hsum256(a_y);
  w.s0 = hsum256(a0);
  w.s1 = hsum256(a1);
  w.s2 = hsum256(a2);
  return w;
}
#endif

WindowKernel pick_window_kernel() {
#if LDV_VISION_AVX2_KERNEL
  if (__builtin_cpu_supports("avx2")) return &window_sums_avx2;
#endif
  return &window_sums_128;
}

// Joint spatial-range mean shift with flat kernels on a CV_32FC3 image, parallel over rows.
//
// The image is first copied into three planes (L, a, b), so a window row is contiguous in each
// plane and is summed several pixels at a time (window_sums_*). The interleaved layout kept the
// compiler from vectorising, and the scalar loop was the largest stage of segment_fast.
cv::Mat mean_shift_filter(const cv::Mat& lab, int hs, double hr, int iterations, int threads) {
  CV_Assert(lab.type() == CV_32FC3);
  const int w = lab.cols, h = lab.rows;
  cv::Mat out(lab.size(), CV_32FC3);
  const float hr2 = static_cast<float>(hr * hr);
  const std::size_t stride = static_cast<std::size_t>(w) + 8;
  const std::size_t plane_size = stride * static_cast<std::size_t>(h);
  std::vector<float> planes(3 * plane_size, 0.0f);
  for (int y = 0; y < h; ++y) {
    const cv::Vec3f* in = lab.ptr<cv::Vec3f>(y);
    const std::size_t row = static_cast<std::size_t>(y) * stride;
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) planes[c * plane_size + row + x] = in[x][c];
  }
  const LabPlanes lp{{planes.data(), planes.data() + plane_size, planes.data() + 2 * plane_size},
                     stride};
  static const WindowKernel kernel = pick_window_kernel();
  cv::parallel_for_(
      cv::Range(0, h),
      [&](const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; ++y) {
          cv::Vec3f* o = out.ptr<cv::Vec3f>(y);
          for (int x = 0; x < w; ++x) {
            float cx = static_cast<float>(x), cy = static_cast<float>(y);
            const std::size_t at = static_cast<std::size_t>(y) * stride + x;
            float c[3] = {lp.plane[0][at], lp.plane[1][at], lp.plane[2][at]};
            for (int it = 0; it < iterations; ++it) {
              // cx, cy stay inside the image (means of pixel positions): +0.5 rounds them.
              const int ix = static_cast<int>(cx + 0.5f), iy = static_cast<int>(cy + 0.5f);
              const int x0 = std::max(0, ix - hs), x1 = std::min(w - 1, ix + hs);
              const int y0 = std::max(0, iy - hs), y1 = std::min(h - 1, iy + hs);
              const WindowSums s = kernel(lp, x0, x1, y0, y1, c, hr2);
              if (s.n <= 0.f) break;
              const float inv = 1.f / s.n;
              const float nx = s.sx * inv, ny = s.sy * inv;
              const float n0 = s.s0 * inv, n1 = s.s1 * inv, n2 = s.s2 * inv;
              const float e0 = n0 - c[0], e1 = n1 - c[1], e2 = n2 - c[2];
              const float shift =
                  std::abs(nx - cx) + std::abs(ny - cy) + std::sqrt(e0 * e0 + e1 * e1 + e2 * e2);
              cx = nx;
              cy = ny;
              c[0] = n0;
              c[1] = n1;
              c[2] = n2;
              if (shift < 0.3f) break;
            }
            o[x] = cv::Vec3f(c[0], c[1], c[2]);
          }
        }
      },
      // Many more stripes than threads: on a loaded machine a descheduled worker no longer holds
      // half the image; the other takes its stripes.
      8.0 * std::max(1, threads));
  return out;
}

}  // namespace

int relabel_compact(cv::Mat& labels) {
  CV_Assert(labels.type() == CV_32S);
  double min_id = 0.0, max_id = 0.0;
  if (!labels.empty()) cv::minMaxLoc(labels, &min_id, &max_id);
  if (min_id >= 0.0 && max_id < 4.0 * static_cast<double>(labels.total()) + 1024.0) {
    // Ids are small non-negative numbers (pixel indices or region ids): a table instead of a
    // hash map (one hash lookup per pixel at full resolution, twice per frame).
    std::vector<int> table(static_cast<std::size_t>(max_id) + 1, -1);
    int next = 0;
    for (int y = 0; y < labels.rows; ++y) {
      int* l = labels.ptr<int>(y);
      for (int x = 0; x < labels.cols; ++x) {
        int& slot = table[static_cast<std::size_t>(l[x])];
        if (slot < 0) slot = next++;
        l[x] = slot;
      }
    }
    return next;
  }
  std::unordered_map<int, int> map;
  map.reserve(1024);
  for (int y = 0; y < labels.rows; ++y) {
    int* l = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x) {
      auto [it, inserted] = map.try_emplace(l[x], static_cast<int>(map.size()));
      l[x] = it->second;
    }
  }
  return static_cast<int>(map.size());
}

namespace {
std::vector<Region> describe_with_lab(const cv::Mat& bgr, const cv::Mat& lab8,
                                      const cv::Mat& labels, int outline_min_px);
}  // namespace

std::vector<Region> describe_regions(const cv::Mat& bgr, const cv::Mat& labels,
                                     int outline_min_px) {
  CV_Assert(bgr.type() == CV_8UC3 && labels.type() == CV_32S && bgr.size() == labels.size());
  cv::Mat lab8;
  cv::cvtColor(bgr, lab8, cv::COLOR_BGR2Lab);
  return describe_with_lab(bgr, lab8, labels, outline_min_px);
}

namespace {
std::vector<Region> describe_with_lab(const cv::Mat& bgr, const cv::Mat& lab8,
                                      const cv::Mat& labels, int outline_min_px) {
  double max_id = 0.0;
  cv::minMaxLoc(labels, nullptr, &max_id);
  const int n = labels.empty() ? 0 : static_cast<int>(max_id) + 1;
  std::vector<Region> regions(static_cast<std::size_t>(n));
  std::vector<cv::Vec3d> sum_bgr(static_cast<std::size_t>(n), cv::Vec3d(0, 0, 0));
  std::vector<cv::Vec3d> sum_lab(static_cast<std::size_t>(n), cv::Vec3d(0, 0, 0));
  std::vector<double> sx(static_cast<std::size_t>(n), 0.0), sy(static_cast<std::size_t>(n), 0.0);
  std::vector<double> grad(static_cast<std::size_t>(n), 0.0);
  std::vector<int> interior(static_cast<std::size_t>(n), 0);
  std::vector<cv::Point> lo(static_cast<std::size_t>(n), cv::Point(labels.cols, labels.rows));
  std::vector<cv::Point> hi(static_cast<std::size_t>(n), cv::Point(-1, -1));
  // Grey as OpenCV's 8-bit BGR2GRAY computes it (fixed point, 14-bit coefficients, rounded); the
  // 3x3 Sobel gradients are taken below at interior pixels only, which never touch the image
  // border. Done here rather than with cvtColor + two Sobel calls: each of those is a parallel
  // dispatch, and on a loaded machine every dispatch waits for a worker to be scheduled.
  cv::Mat grey(bgr.size(), CV_8U);
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* c = bgr.ptr<cv::Vec3b>(y);
    std::uint8_t* g = grey.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x)
      g[x] = static_cast<std::uint8_t>((c[x][0] * 1868 + c[x][1] * 9617 + c[x][2] * 4899 + 8192) >>
                                       14);
  }
  // Row by row in runs of one label: the per-region bookkeeping (area, extent, centroid sums) is
  // done once per run, the colour and gradient sums in local integers, so the per-pixel work is a
  // few additions (the scatter into region arrays at every pixel was most of this stage). Every
  // sum is of integers, so the result is the same as the per-pixel version's.
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const int* up = y > 0 ? labels.ptr<int>(y - 1) : nullptr;
    const int* down = y + 1 < labels.rows ? labels.ptr<int>(y + 1) : nullptr;
    const cv::Vec3b* c = bgr.ptr<cv::Vec3b>(y);
    const cv::Vec3b* lb = lab8.ptr<cv::Vec3b>(y);
    const std::uint8_t* g_up = y > 0 ? grey.ptr<std::uint8_t>(y - 1) : nullptr;
    const std::uint8_t* g_mid = grey.ptr<std::uint8_t>(y);
    const std::uint8_t* g_dn = y + 1 < labels.rows ? grey.ptr<std::uint8_t>(y + 1) : nullptr;
    for (int x = 0; x < labels.cols;) {
      const int label = l[x];
      int end = x + 1;
      while (end < labels.cols && l[end] == label) ++end;
      const auto id = static_cast<std::size_t>(label);
      int b0 = 0, b1 = 0, b2 = 0, l0 = 0, l1 = 0, l2 = 0;
      for (int i = x; i < end; ++i) {
        b0 += c[i][0];
        b1 += c[i][1];
        b2 += c[i][2];
        l0 += lb[i][0];  // 8-bit units; the mean is converted
        l1 += lb[i][1];
        l2 += lb[i][2];
      }
      const int len = end - x;
      regions[id].area_px += len;
      sum_bgr[id] += cv::Vec3d(b0, b1, b2);
      sum_lab[id] += cv::Vec3d(l0, l1, l2);
      sx[id] += 0.5 * static_cast<double>(len) * (x + end - 1);
      sy[id] += static_cast<double>(len) * y;
      lo[id].x = std::min(lo[id].x, x);
      lo[id].y = std::min(lo[id].y, y);
      hi[id].x = std::max(hi[id].x, end - 1);
      hi[id].y = std::max(hi[id].y, y);
      // Interior pixels: both horizontal neighbours in the run, both vertical ones the same label.
      if (up && down) {
        int g = 0, cnt = 0;
        for (int i = x + 1; i < end - 1; ++i) {
          if (up[i] == label && down[i] == label) {
            const int sobel_x = (g_up[i + 1] - g_up[i - 1]) + 2 * (g_mid[i + 1] - g_mid[i - 1]) +
                                (g_dn[i + 1] - g_dn[i - 1]);
            const int sobel_y = (g_dn[i - 1] + 2 * g_dn[i] + g_dn[i + 1]) -
                                (g_up[i - 1] + 2 * g_up[i] + g_up[i + 1]);
            g += std::abs(sobel_x) + std::abs(sobel_y);
            ++cnt;
          }
        }
        grad[id] += g / 8.0;
        interior[id] += cnt;
      }
      x = end;
    }
  }
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    Region& r = regions[k];
    r.id = i;
    if (r.area_px == 0) continue;
    const double a = r.area_px;
    r.bbox = cv::Rect(lo[k], hi[k] + cv::Point(1, 1));
    r.centroid_px = {sx[k] / a, sy[k] / a};
    r.mean_bgr = sum_bgr[k] / a;
    const cv::Vec3d lab8_mean = sum_lab[k] / a;  // lab_from_8u is affine: convert the mean
    r.mean_lab =
        cv::Vec3d(lab8_mean[0] * (100.0 / 255.0), lab8_mean[1] - 128.0, lab8_mean[2] - 128.0);
    const double b = r.mean_bgr[0], g = r.mean_bgr[1], red = r.mean_bgr[2];
    r.red_reflectance = red / 255.0;
    r.redness = std::max(0.0, red - std::max(g, b)) / 255.0;
    const double mx = std::max({b, g, red}), mn = std::min({b, g, red});
    const double saturation = mx > 0.0 ? (mx - mn) / mx : 0.0;
    r.whiteness = (mn / 255.0) * (1.0 - saturation);
    const double mean_grad = interior[k] > 0 ? grad[k] / interior[k] : 0.0;
    r.smoothness = 1.0 / (1.0 + mean_grad / 4.0);
  }
  // Outlines, the costly part (one mask per large region): in parallel over the regions.
  cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      Region& r = regions[static_cast<std::size_t>(i)];
      if (r.area_px < outline_min_px || r.area_px == 0) continue;
      const cv::Mat mask = labels(r.bbox) == i;
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE, r.bbox.tl());
      double best = -1.0;
      for (const auto& ct : contours) {
        const double ca = cv::contourArea(ct);
        if (ca > best) {
          best = ca;
          cv::approxPolyDP(ct, r.outline, 1.0, true);
        }
      }
    }
  });
  return regions;
}
}  // namespace

Segmentation segment_baseline(const cv::Mat& bgr, const BaselineSegmentParams& params) {
  CV_Assert(bgr.type() == CV_8UC3);
  cv::Mat filtered;
  cv::pyrMeanShiftFiltering(bgr, filtered, params.spatial_radius_px, params.colour_radius,
                            params.max_level);
  const int tol = params.label_tolerance;
  Segmentation seg;
  seg.labels = label_connected(bgr.size(), [&](int y0, int x0, int y1, int x1) {
    const cv::Vec3b a = filtered.at<cv::Vec3b>(y0, x0), b = filtered.at<cv::Vec3b>(y1, x1);
    return std::abs(a[0] - b[0]) <= tol && std::abs(a[1] - b[1]) <= tol &&
           std::abs(a[2] - b[2]) <= tol;
  });
  cv::Mat colour;
  filtered.convertTo(colour, CV_32FC3);
  merge_small_regions(seg.labels, colour, params.min_region_px);
  seg.regions = describe_regions(bgr, seg.labels, params.outline_min_px);
  return seg;
}

Segmentation segment_fast(const cv::Mat& bgr, const FastSegmentParams& params,
                          SegmentTimings* timings) {
  CV_Assert(bgr.type() == CV_8UC3);
  using clock = std::chrono::steady_clock;
  auto t_prev = clock::now();
  auto lap = [&](double* slot) {
    const auto now = clock::now();
    if (timings) *slot = std::chrono::duration<double, std::milli>(now - t_prev).count();
    t_prev = now;
  };
  SegmentTimings dummy;
  SegmentTimings& tm = timings ? *timings : dummy;

  const int ds = std::max(1, params.downscale);
  const cv::Size small_size(std::max(1, (bgr.cols + ds / 2) / ds),
                            std::max(1, (bgr.rows + ds / 2) / ds));
  cv::Mat small_bgr;
  if (ds > 1)
    cv::resize(bgr, small_bgr, small_size, 0, 0, cv::INTER_AREA);
  else
    small_bgr = bgr;
  const cv::Mat lab = lab_float(small_bgr);
  lap(&tm.reduce_ms);
  const cv::Mat filtered = mean_shift_filter(lab, params.spatial_radius_px, params.colour_radius,
                                             params.iterations, params.threads);
  lap(&tm.mean_shift_ms);
  const float d2 = static_cast<float>(params.label_distance * params.label_distance);
  cv::Mat small_labels = label_connected(small_size, [&](int y0, int x0, int y1, int x1) {
    const cv::Vec3f d = filtered.at<cv::Vec3f>(y0, x0) - filtered.at<cv::Vec3f>(y1, x1);
    return d.dot(d) <= d2;
  });
  merge_small_regions(small_labels, filtered, std::max(1, params.min_region_px / (ds * ds)));
  lap(&tm.label_ms);

  // Full-resolution Lab once, for the boundary refinement and the region statistics (a
  // cvtColor per boundary cell cost more than the whole frame at once).
  cv::Mat full_lab8;
  cv::cvtColor(bgr, full_lab8, cv::COLOR_BGR2Lab);
  Segmentation seg;
  if (ds == 1) {
    seg.labels = small_labels;
  } else {
    cv::resize(small_labels, seg.labels, bgr.size(), 0, 0, cv::INTER_NEAREST);
    if (params.refine_boundaries) {
      // Region colours at the reduced scale; then every full-resolution pixel of a cell next to
      // another region goes to whichever neighbouring region is closest in colour. Interior
      // cells (most of the image) are left as they are.
      double max_id = 0.0;
      cv::minMaxLoc(small_labels, nullptr, &max_id);
      const int n = static_cast<int>(max_id) + 1;
      std::vector<cv::Vec3d> sum(static_cast<std::size_t>(n), cv::Vec3d(0, 0, 0));
      std::vector<int> cnt(static_cast<std::size_t>(n), 0);
      for (int y = 0; y < small_size.height; ++y) {
        const int* l = small_labels.ptr<int>(y);
        const cv::Vec3f* c = lab.ptr<cv::Vec3f>(y);
        for (int x = 0; x < small_size.width; ++x) {
          const auto id = static_cast<std::size_t>(l[x]);
          sum[id] += cv::Vec3d(c[x][0], c[x][1], c[x][2]);
          ++cnt[id];
        }
      }
      std::vector<cv::Vec3f> mean(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const cv::Vec3d m = sum[k] / std::max(cnt[k], 1);
        mean[k] =
            cv::Vec3f(static_cast<float>(m[0]), static_cast<float>(m[1]), static_cast<float>(m[2]));
      }
      const int sw = small_size.width, sh = small_size.height;
      // Boundary cells and their candidate regions.
      struct Cell {
        int sx, sy, n;
        int cand[9];
      };
      std::vector<Cell> cells;
      for (int sy = 0; sy < sh; ++sy) {
        for (int sx = 0; sx < sw; ++sx) {
          Cell c{sx, sy, 0, {}};
          for (int dy = -1; dy <= 1; ++dy) {
            const int yy = sy + dy;
            if (yy < 0 || yy >= sh) continue;
            const int* row = small_labels.ptr<int>(yy);
            for (int dx = -1; dx <= 1; ++dx) {
              const int xx = sx + dx;
              if (xx < 0 || xx >= sw) continue;
              const int l = row[xx];
              if (std::find(c.cand, c.cand + c.n, l) == c.cand + c.n) c.cand[c.n++] = l;
            }
          }
          if (c.n > 1) cells.push_back(c);
        }
      }
      cv::Mat& full = seg.labels;
      const double fx = static_cast<double>(bgr.cols) / sw, fy = static_cast<double>(bgr.rows) / sh;
      cv::parallel_for_(
          cv::Range(0, static_cast<int>(cells.size())),
          [&](const cv::Range& range) {
            for (int i = range.start; i < range.end; ++i) {
              const Cell& c = cells[static_cast<std::size_t>(i)];
              // Pixels that INTER_NEAREST mapped to this cell.
              const int x0 = static_cast<int>(std::ceil(c.sx * fx - 1e-9));
              const int x1 =
                  std::min(bgr.cols, static_cast<int>(std::ceil((c.sx + 1) * fx - 1e-9)));
              const int y0 = static_cast<int>(std::ceil(c.sy * fy - 1e-9));
              const int y1 =
                  std::min(bgr.rows, static_cast<int>(std::ceil((c.sy + 1) * fy - 1e-9)));
              if (x1 <= x0 || y1 <= y0) continue;
              for (int y = y0; y < y1; ++y) {
                const cv::Vec3b* px = full_lab8.ptr<cv::Vec3b>(y);
                int* out = full.ptr<int>(y);
                for (int x = x0; x < x1; ++x) {
                  const cv::Vec3f col = lab_from_8u(px[x]);
                  int best = out[x];
                  float best_d = std::numeric_limits<float>::max();
                  for (int k = 0; k < c.n; ++k) {
                    const cv::Vec3f d = col - mean[static_cast<std::size_t>(c.cand[k])];
                    const float dd = d.dot(d);
                    if (dd < best_d) {
                      best_d = dd;
                      best = c.cand[k];
                    }
                  }
                  out[x] = best;
                }
              }
            }
          },
          8.0 * std::max(1, params.threads));
      relabel_compact(seg.labels);
    }
  }
  lap(&tm.refine_ms);
  seg.regions = describe_with_lab(bgr, full_lab8, seg.labels, params.outline_min_px);
  lap(&tm.describe_ms);
  return seg;
}

double adjusted_rand_index(const cv::Mat& labels, const cv::Mat& reference, int stride,
                           int ignore_label) {
  CV_Assert(labels.type() == CV_32S && reference.type() == CV_32S &&
            labels.size() == reference.size());
  stride = std::max(1, stride);
  std::unordered_map<std::uint64_t, std::int64_t> joint;
  std::unordered_map<int, std::int64_t> rows, cols;
  std::int64_t total = 0;
  for (int y = 0; y < labels.rows; y += stride) {
    const int* a = labels.ptr<int>(y);
    const int* b = reference.ptr<int>(y);
    for (int x = 0; x < labels.cols; x += stride) {
      if (b[x] == ignore_label) continue;
      const std::uint64_t key =
          (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a[x])) << 32) |
          static_cast<std::uint32_t>(b[x]);
      ++joint[key];
      ++rows[a[x]];
      ++cols[b[x]];
      ++total;
    }
  }
  auto c2 = [](std::int64_t v) {
    return 0.5 * static_cast<double>(v) * static_cast<double>(v - 1);
  };
  double sum_ij = 0.0, sum_a = 0.0, sum_b = 0.0;
  for (const auto& [k, v] : joint) sum_ij += c2(v);
  for (const auto& [k, v] : rows) sum_a += c2(v);
  for (const auto& [k, v] : cols) sum_b += c2(v);
  const double all = c2(total);
  if (all <= 0.0) return 1.0;
  const double expected = sum_a * sum_b / all;
  const double max_index = 0.5 * (sum_a + sum_b);
  if (max_index - expected == 0.0) return 1.0;  // both partitions trivial and identical
  return (sum_ij - expected) / (max_index - expected);
}

namespace {
cv::Mat boundary_map(const cv::Mat& labels) {
  cv::Mat b = cv::Mat::zeros(labels.size(), CV_8U);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const int* down = y + 1 < labels.rows ? labels.ptr<int>(y + 1) : nullptr;
    std::uint8_t* o = b.ptr<std::uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if ((x + 1 < labels.cols && l[x + 1] != l[x]) || (down && down[x] != l[x])) o[x] = 255;
    }
  }
  return b;
}
}  // namespace

double boundary_recall(const cv::Mat& labels, const cv::Mat& reference, int tolerance_px) {
  CV_Assert(labels.type() == CV_32S && reference.type() == CV_32S &&
            labels.size() == reference.size());
  const cv::Mat ref_b = boundary_map(reference);
  const int n_ref = cv::countNonZero(ref_b);
  if (n_ref == 0) return 1.0;
  cv::Mat pred_b = boundary_map(labels);
  if (tolerance_px > 0)
    cv::dilate(pred_b, pred_b,
               cv::getStructuringElement(cv::MORPH_RECT,
                                         cv::Size(2 * tolerance_px + 1, 2 * tolerance_px + 1)));
  return static_cast<double>(cv::countNonZero(ref_b & pred_b)) / n_ref;
}

}  // namespace ldv::vision
