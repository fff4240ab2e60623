#include "ldv/vision/spot.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <opencv2/imgproc.hpp>

namespace ldv::vision {
namespace {

cv::Point round_px(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
}

// Robust noise sigma of a CV_32F image from the median absolute deviation of a subsample.
double robust_sigma(const cv::Mat& img, int stride = 3) {
  std::vector<float> v;
  v.reserve(static_cast<std::size_t>(img.total() / (stride * stride) + 16));
  for (int y = 0; y < img.rows; y += stride) {
    const float* row = img.ptr<float>(y);
    for (int x = (y / stride) % stride; x < img.cols; x += stride) v.push_back(row[x]);
  }
  if (v.size() < 8) return 1.0;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  const float med = *mid;
  for (float& x : v) x = std::abs(x - med);
  std::nth_element(v.begin(), mid, v.end());
  return 1.4826 * static_cast<double>(*mid);
}

// Unweighted centroid of a CV_8U mask (non-zero pixels), offset by `origin`.
std::optional<Eigen::Vector2d> mask_centroid(const cv::Mat& mask, cv::Point origin, int* area) {
  const cv::Moments m = cv::moments(mask, true);
  if (m.m00 <= 0.0) return std::nullopt;
  if (area) *area = static_cast<int>(std::lround(m.m00));
  return Eigen::Vector2d(m.m10 / m.m00 + origin.x, m.m01 / m.m00 + origin.y);
}

}  // namespace

cv::Mat SpotSearchRegion::mask(cv::Size size) const {
  if (empty()) return cv::Mat(size, CV_8U, cv::Scalar(255));
  constexpr int kShift = 4;  // sub-pixel drawing
  constexpr double kScale = 1 << kShift;
  auto fixed = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround(p.x() * kScale)),
                     static_cast<int>(std::lround(p.y() * kScale)));
  };
  cv::Mat seed_mask, line_mask;
  if (seed) {
    seed_mask = cv::Mat::zeros(size, CV_8U);
    cv::circle(seed_mask, fixed(*seed), static_cast<int>(std::lround(seed_radius_px * kScale)),
               cv::Scalar(255), cv::FILLED, cv::LINE_8, kShift);
  }
  if (!epipolar.empty()) {
    line_mask = cv::Mat::zeros(size, CV_8U);
    std::vector<cv::Point> pts;
    pts.reserve(epipolar.size());
    for (const auto& p : epipolar) pts.push_back(fixed(p));
    const int thickness = std::max(1, static_cast<int>(std::lround(2.0 * epipolar_half_width_px)));
    if (pts.size() == 1) {
      cv::circle(line_mask, pts[0], static_cast<int>(std::lround(epipolar_half_width_px * kScale)),
                 cv::Scalar(255), cv::FILLED, cv::LINE_8, kShift);
    } else {
      cv::polylines(line_mask, pts, false, cv::Scalar(255), thickness, cv::LINE_8, kShift);
    }
  }
  if (!seed_mask.empty() && !line_mask.empty()) {
    cv::Mat both = seed_mask & line_mask;
    // A seed off the line (stale prediction) must not make the search empty.
    return cv::countNonZero(both) > 0 ? both : (seed_mask | line_mask);
  }
  return seed_mask.empty() ? line_mask : seed_mask;
}

cv::Mat redness_image(const cv::Mat& bgr) {
  CV_Assert(bgr.type() == CV_8UC3);
  cv::Mat out(bgr.size(), CV_32F);
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* in = bgr.ptr<cv::Vec3b>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      o[x] = static_cast<float>(in[x][2]) - static_cast<float>(std::max(in[x][0], in[x][1]));
    }
  }
  return out;
}

std::optional<SpotDetection> detect_spot_paper(const cv::Mat& frame_bgr,
                                               const SpotSearchRegion& region,
                                               const PaperSpotParams& params) {
  if (frame_bgr.empty() || frame_bgr.type() != CV_8UC3) return std::nullopt;
  cv::Mat red = redness_image(frame_bgr);
  const cv::Mat search = region.mask(frame_bgr.size());
  const cv::Rect image_rect(0, 0, frame_bgr.cols, frame_bgr.rows);

  // Automatic mode: the reddest searchable pixel; interactive mode: the click itself.
  cv::Point seed;
  if (region.seed) {
    seed = round_px(*region.seed);
  } else {
    double max_v = 0.0;
    cv::minMaxLoc(red, nullptr, &max_v, nullptr, &seed, search);
    if (max_v <= 0.0) return std::nullopt;
  }
  // "Red-like" is relative to the surface the spot is on: subtract the median redness around the
  // seed, so a spot on a red or pink surface is measured against that surface.
  {
    const int h = params.background_half_px;
    const cv::Rect bg_win = cv::Rect(seed.x - h, seed.y - h, 2 * h + 1, 2 * h + 1) & image_rect;
    if (bg_win.empty()) return std::nullopt;
    std::vector<float> v;
    v.reserve(static_cast<std::size_t>(bg_win.area()));
    for (int y = bg_win.y; y < bg_win.br().y; ++y) {
      const float* row = red.ptr<float>(y);
      for (int x = bg_win.x; x < bg_win.br().x; ++x) v.push_back(row[x]);
    }
    auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    red -= std::max(0.0f, *mid);
  }
  cv::Mat red8;
  red.convertTo(red8, CV_8U);  // saturates negatives to 0

  for (int attempt = 1; attempt <= params.max_attempts; ++attempt) {
    // Snap the seed to the nearest laser-like pixel inside the search region.
    const int r = static_cast<int>(std::ceil(region.seed_radius_px));
    const cv::Rect win = cv::Rect(seed.x - r, seed.y - r, 2 * r + 1, 2 * r + 1) & image_rect;
    if (win.empty()) return std::nullopt;
    cv::Point snapped(-1, -1);
    long best_d2 = -1;
    for (int y = win.y; y < win.br().y; ++y) {
      const float* row = red.ptr<float>(y);
      const std::uint8_t* m = search.ptr<std::uint8_t>(y);
      for (int x = win.x; x < win.br().x; ++x) {
        if (!m[x] || row[x] < params.min_seed_redness) continue;
        const long d2 = static_cast<long>(x - seed.x) * (x - seed.x) +
                        static_cast<long>(y - seed.y) * (y - seed.y);
        if (best_d2 < 0 || d2 < best_d2) {
          best_d2 = d2;
          snapped = {x, y};
        }
      }
    }
    if (best_d2 < 0) return std::nullopt;

    // Flood fill: everything connected to the seed that is at least about as red as it.
    const int seed_v = red8.at<std::uint8_t>(snapped);
    const int lo_bound = std::max(static_cast<int>(0.5 * params.min_seed_redness),
                                  seed_v - static_cast<int>(params.flood_tolerance));
    cv::Mat ff_mask = cv::Mat::zeros(red8.rows + 2, red8.cols + 2, CV_8U);
    cv::Rect ff_rect;
    const int area = cv::floodFill(
        red8, ff_mask, snapped, cv::Scalar(), &ff_rect, cv::Scalar(seed_v - lo_bound),
        cv::Scalar(255), 8 | cv::FLOODFILL_FIXED_RANGE | cv::FLOODFILL_MASK_ONLY | (255 << 8));
    if (area <= 0 || area > params.max_region_px) return std::nullopt;
    const cv::Mat flood = ff_mask(cv::Rect(1, 1, red8.cols, red8.rows));
    const auto c1 = mask_centroid(flood(ff_rect), ff_rect.tl(), nullptr);
    if (!c1) return std::nullopt;

    // Nearby speckle blobs: threshold the red-like pixels of a neighbourhood at the Otsu level of
    // their histogram, then close the gaps between them (dilation, then erosion). Isolated pixels
    // need no opening: only the component overlapping the flood fill is kept.
    const double radius = std::sqrt(area / 3.14159265358979323846);
    const int half = std::max(params.min_neighbourhood_px,
                              static_cast<int>(std::ceil(params.neighbourhood_scale * radius)));
    const cv::Point cc = round_px(*c1);
    const cv::Rect nb = cv::Rect(cc.x - half, cc.y - half, 2 * half + 1, 2 * half + 1) & image_rect;
    const cv::Mat red_nb = red8(nb);
    int hist[256] = {0};
    int n_red = 0;
    const int red_like = static_cast<int>(0.5 * params.min_seed_redness);
    for (int y = 0; y < red_nb.rows; ++y) {
      const std::uint8_t* row = red_nb.ptr<std::uint8_t>(y);
      for (int x = 0; x < red_nb.cols; ++x) {
        if (row[x] >= red_like) {
          ++hist[row[x]];
          ++n_red;
        }
      }
    }
    int threshold = red_like;
    if (n_red > 0) {  // Otsu on the histogram of red-like pixels
      double sum_all = 0.0;
      for (int i = 0; i < 256; ++i) sum_all += static_cast<double>(i) * hist[i];
      double sum_b = 0.0, w_b = 0.0, best = -1.0;
      for (int t = red_like; t < 255; ++t) {
        w_b += hist[t];
        if (w_b <= 0.0) continue;
        const double w_f = n_red - w_b;
        if (w_f <= 0.0) break;
        sum_b += static_cast<double>(t) * hist[t];
        const double mb = sum_b / w_b, mf = (sum_all - sum_b) / w_f;
        const double between = w_b * w_f * (mb - mf) * (mb - mf);
        if (between > best) {
          best = between;
          threshold = t + 1;
        }
      }
      // A flat (fully saturated or single-level) neighbourhood keeps every red-like pixel.
      threshold = std::min(threshold, std::max(red_like, seed_v - 1));
    }
    cv::Mat binary = red_nb >= threshold;
    const cv::Mat kernel = cv::getStructuringElement(
        cv::MORPH_ELLIPSE, cv::Size(params.close_kernel_px, params.close_kernel_px));
    cv::morphologyEx(binary, binary, cv::MORPH_CLOSE, kernel);
    cv::Mat labels;
    const int n = cv::connectedComponents(binary, labels, 8, CV_32S);
    // The solid region is the component that overlaps the flood fill most.
    std::vector<int> overlap(static_cast<std::size_t>(n), 0);
    const cv::Mat flood_nb = flood(nb);
    for (int y = 0; y < labels.rows; ++y) {
      const int* l = labels.ptr<int>(y);
      const std::uint8_t* f = flood_nb.ptr<std::uint8_t>(y);
      for (int x = 0; x < labels.cols; ++x)
        if (l[x] > 0 && f[x]) ++overlap[static_cast<std::size_t>(l[x])];
    }
    int best_label = 0;
    for (int i = 1; i < n; ++i)
      if (overlap[static_cast<std::size_t>(i)] > overlap[static_cast<std::size_t>(best_label)])
        best_label = i;
    std::optional<Eigen::Vector2d> c2;
    int solid_area = 0;
    if (best_label > 0) c2 = mask_centroid(labels == best_label, nb.tl(), &solid_area);
    if (!c2) {
      seed = cc;
      continue;
    }
    const double gap = (*c1 - *c2).norm();
    if (gap <= params.agree_px) {
      SpotDetection d;
      d.pixel = 0.5 * (*c1 + *c2);
      // The paper has no noise model; half the centroid disagreement, floored at the paper's
      // measured repeatability, is the honest statement.
      d.uncertainty_px = std::max(0.5 * gap, 0.25);
      const cv::Mat solid = labels == best_label;
      d.score = cv::mean(red_nb, solid)[0];
      d.area_px = solid_area;
      d.attempts = attempt;
      return d;
    }
    seed = round_px(*c2);
  }
  return std::nullopt;
}

namespace {

// The laser's weighting of a BGR difference: mostly red (633 nm), but a bright spot saturates the
// red channel and spills into green and blue, so those count at half weight.
cv::Mat laser_weighted(const cv::Mat& diff_f3, cv::Mat* channels = nullptr) {
  cv::Mat local[3];
  cv::Mat* ch = channels ? channels : local;
  cv::split(diff_f3, ch);
  return ch[2] + 0.5f * (ch[0] + ch[1]);
}

// The difference detector on a laser-on frame and a laser-off reference (CV_32FC3: one frame,
// or the mean of the frames either side). `off_change` (CV_32F, laser-weighted, may be empty) is
// what changed between two laser-off frames: anything significant there under a candidate is
// motion, not the laser.
std::optional<SpotDetection> detect_in_difference(const cv::Mat& laser_on_bgr, const cv::Mat& on_f,
                                                  const cv::Mat& off_f, const cv::Mat& off_change,
                                                  const SpotSearchRegion& region,
                                                  const DifferenceSpotParams& params) {
  const cv::Size size = laser_on_bgr.size();
  const cv::Rect image_rect(0, 0, size.width, size.height);
  const cv::Mat diff = on_f - off_f;
  cv::Mat ch[3];
  const cv::Mat signal = laser_weighted(diff, ch);

  const double sigma = std::max(robust_sigma(signal), 0.5);
  cv::Mat smooth;
  cv::GaussianBlur(signal, smooth, cv::Size(0, 0), params.smooth_sigma_px);
  // Noise of the smoothed image: sigma times the L2 norm of the (separable) kernel.
  const cv::Mat k1 =
      cv::getGaussianKernel(2 * static_cast<int>(std::ceil(3.0 * params.smooth_sigma_px)) + 1,
                            params.smooth_sigma_px, CV_64F);
  const double k_norm2 = cv::norm(k1, cv::NORM_L2SQR);
  const double sigma_smooth = sigma * k_norm2;  // ||k1 (x) k1||_2 = ||k1||_2^2

  cv::Mat off_smooth;
  double sigma_off_smooth = 0.0;
  if (!off_change.empty()) {
    cv::GaussianBlur(off_change, off_smooth, cv::Size(0, 0), params.smooth_sigma_px);
    sigma_off_smooth = std::max(robust_sigma(off_change), 0.5) * k_norm2;
  }

  const cv::Mat search = region.mask(size);
  const double min_peak = std::max(params.detect_sigma * sigma_smooth, params.min_peak);
  cv::Mat tried;  // grown region of the last candidate, so the next one is looked for elsewhere
  const int mr = std::max(1, static_cast<int>(std::lround(params.merge_radius_px)));

  // One candidate: the peak of the smoothed difference at peak_at, merged with its speckle blobs
  // and put through the colour and motion tests.
  auto try_peak = [&](cv::Point peak_at, double peak) -> std::optional<SpotDetection> {
    // Merge the speckle blobs: everything above a fraction of the peak within merge radius of the
    // blob holding the peak.
    const double level = std::max(params.merge_fraction * peak, 3.0 * sigma_smooth);
    cv::Mat above = smooth > level;
    cv::Mat grown;
    cv::dilate(above, grown,
               cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * mr + 1, 2 * mr + 1)));
    cv::Mat comp = cv::Mat::zeros(size.height + 2, size.width + 2, CV_8U);
    cv::Rect comp_rect;
    cv::floodFill(grown, comp, peak_at, cv::Scalar(), &comp_rect, cv::Scalar(0), cv::Scalar(0),
                  8 | cv::FLOODFILL_MASK_ONLY | (255 << 8));
    cv::Mat merged = above & comp(cv::Rect(1, 1, size.width, size.height));
    tried = comp(cv::Rect(1, 1, size.width, size.height));
    const int area = cv::countNonZero(merged(comp_rect));
    if (area <= 0 || area > params.max_area_px) return std::nullopt;

    // Colour test: a laser adds red; people, lights and shadows change all channels. A pixel is
    // laser-like when its red gain exceeds its green and blue gains by more than the noise, or when
    // its red channel rose into saturation (a bright spot on a light surface clips red first, while
    // the green and blue crosstalk keeps growing, so the clipped core has lost its colour but not
    // its cause). The laser-like share of the region's signal must reach min_red_fraction; noise
    // in the dim halo only carries the halo's small weight.
    const double sigma_red = std::max(robust_sigma(ch[2]), 0.5);
    double laser_like = 0.0, total = 0.0;
    cv::Mat region_signal = cv::max(signal(comp_rect), 0.0);
    region_signal.setTo(0.0f, merged(comp_rect) == 0);
    const cv::Moments mo = cv::moments(region_signal, false);
    for (int y = comp_rect.y; y < comp_rect.br().y; ++y) {
      const std::uint8_t* m = merged.ptr<std::uint8_t>(y);
      const cv::Vec3f* d = diff.ptr<cv::Vec3f>(y);
      const float* sg = signal.ptr<float>(y);
      const cv::Vec3b* on_row = laser_on_bgr.ptr<cv::Vec3b>(y);
      const cv::Vec3f* off_row = off_f.ptr<cv::Vec3f>(y);
      for (int x = comp_rect.x; x < comp_rect.br().x; ++x) {
        if (!m[x] || sg[x] <= 0.0f) continue;
        const bool clipped_red = on_row[x][2] >= 250 && off_row[x][2] < 250.0f;
        // On a surface whose red is already clipped (a bright red poster) the laser cannot show
        // in red at all; only its crosstalk into green and blue does. Such a pixel is judged by
        // the brightening alone (the motion test below still rejects a moving edge).
        const bool red_blind = off_row[x][2] >= 250.0f && d[x][0] > 0.0f && d[x][1] > 0.0f;
        const bool red_gain = d[x][2] - std::max(d[x][0], d[x][1]) > 2.5 * sigma_red;
        total += sg[x];
        if (clipped_red || red_gain || red_blind) laser_like += sg[x];
      }
    }
    if (total <= 0.0 || laser_like < params.min_red_fraction * total) return std::nullopt;
    // Motion test: a laser only adds light, while anything that moved between the two frames
    // (a person, a door) also darkens pixels next to where it brightened them. Significant
    // negative change around the region, against the region's positive signal, rejects it.
    {
      const int g = mr + 2;
      const cv::Rect around = cv::Rect(comp_rect.x - g, comp_rect.y - g, comp_rect.width + 2 * g,
                                       comp_rect.height + 2 * g) &
                              image_rect;
      double negative = 0.0;
      const float neg_level = static_cast<float>(-3.0 * sigma_smooth);
      for (int y = around.y; y < around.br().y; ++y) {
        const float* sm = smooth.ptr<float>(y);
        for (int x = around.x; x < around.br().x; ++x)
          if (sm[x] < neg_level) negative -= sm[x];
      }
      double positive = 0.0;
      for (int y = comp_rect.y; y < comp_rect.br().y; ++y) {
        const float* sm = smooth.ptr<float>(y);
        const std::uint8_t* m = merged.ptr<std::uint8_t>(y);
        for (int x = comp_rect.x; x < comp_rect.br().x; ++x)
          if (m[x]) positive += sm[x];
      }
      if (negative > params.max_negative_fraction * positive) return std::nullopt;
      // Three-frame test: the laser is only in the middle frame, so the two laser-off frames
      // agree under a spot (up to noise); a moving object changes between them as well. This
      // catches what the colour and darkening tests cannot: a red object whose change is
      // red-positive and whose darkening falls outside the margin.
      if (!off_smooth.empty()) {
        double moved = 0.0;
        const auto moved_level = static_cast<float>(3.0 * sigma_off_smooth);
        for (int y = around.y; y < around.br().y; ++y) {
          const float* sm = off_smooth.ptr<float>(y);
          for (int x = around.x; x < around.br().x; ++x)
            if (std::abs(sm[x]) > moved_level) moved += std::abs(sm[x]);
        }
        if (moved > params.max_off_change_fraction * positive) return std::nullopt;
      }
    }
    if (mo.m00 <= 0.0) return std::nullopt;

    // Start from the intensity centroid of the merged region; its second moment sizes the window.
    Eigen::Vector2d c(mo.m10 / mo.m00 + comp_rect.x, mo.m01 / mo.m00 + comp_rect.y);
    const Eigen::Vector2d c_region = c;
    const double spot_sigma = std::sqrt(std::max((mo.mu20 + mo.mu02) / (2.0 * mo.m00), 0.25));
    const double w = std::clamp(params.window_scale * spot_sigma, 1.0, 40.0);
    const double inv2w2 = 1.0 / (2.0 * w * w);
    const int half = static_cast<int>(std::ceil(3.0 * w));

    // Fixed point of the Gaussian-windowed centroid: for a symmetric spot it is the centre, and a
    // uniform offset in the difference (exposure drift) does not move it.
    double var_x = 0.0, var_y = 0.0, sum_sg = 0.0;
    for (int it = 0; it < params.centroid_iterations; ++it) {
      const cv::Rect win =
          cv::Rect(static_cast<int>(std::floor(c.x())) - half,
                   static_cast<int>(std::floor(c.y())) - half, 2 * half + 2, 2 * half + 2) &
          image_rect;
      double sx = 0.0, sy = 0.0, s = 0.0, vx = 0.0, vy = 0.0;
      for (int y = win.y; y < win.br().y; ++y) {
        const float* row = signal.ptr<float>(y);
        const double dy = y - c.y();
        for (int x = win.x; x < win.br().x; ++x) {
          const double dx = x - c.x();
          const double g = std::exp(-(dx * dx + dy * dy) * inv2w2);
          const double sg = row[x] * g;
          sx += sg * x;
          sy += sg * y;
          s += sg;
          vx += g * g * dx * dx;
          vy += g * g * dy * dy;
        }
      }
      if (s <= 0.0) return std::nullopt;
      const Eigen::Vector2d next(sx / s, sy / s);
      const double step = (next - c).norm();
      c = next;
      var_x = vx;
      var_y = vy;
      sum_sg = s;
      if (step < 1e-4) break;
    }
    if (!image_rect.contains(cv::Point(static_cast<int>(c.x()), static_cast<int>(c.y()))))
      return std::nullopt;

    SpotDetection d;
    d.pixel = c;
    const double noise_var = sigma * sigma * (var_x + var_y) / (sum_sg * sum_sg);
    // A speckled spot is asymmetric: the windowed and the region centroid then disagree, and half
    // of that disagreement is kept as a (heuristic) shape term.
    const double shape = 0.5 * (c - c_region).norm();
    d.uncertainty_px = std::sqrt(noise_var + shape * shape);
    d.score = peak / sigma_smooth;
    d.area_px = area;
    return d;
  };

  // The brightest candidate that passes is the spot; a brighter change that fails the tests (a
  // person walking through the search band) no longer hides it.
  cv::Mat remaining = search.clone();
  for (int k = 0; k < std::max(1, params.max_candidates); ++k) {
    double peak = 0.0;
    cv::Point peak_at;
    cv::minMaxLoc(smooth, nullptr, &peak, nullptr, &peak_at, remaining);
    if (peak < min_peak) return std::nullopt;
    tried.release();
    if (auto d = try_peak(peak_at, peak)) return d;
    if (tried.empty()) {
      cv::circle(remaining, peak_at, mr, cv::Scalar(0), cv::FILLED);
    } else {
      remaining.setTo(0, tried);
    }
    remaining.at<std::uint8_t>(peak_at) = 0;
  }
  return std::nullopt;
}

bool same_bgr_frames(std::initializer_list<const cv::Mat*> frames) {
  const cv::Mat& first = **frames.begin();
  if (first.empty() || first.type() != CV_8UC3) return false;
  for (const cv::Mat* f : frames)
    if (f->size() != first.size() || f->type() != CV_8UC3) return false;
  return true;
}

}  // namespace

std::optional<SpotDetection> detect_spot_difference(const cv::Mat& laser_on_bgr,
                                                    const cv::Mat& laser_off_bgr,
                                                    const SpotSearchRegion& region,
                                                    const DifferenceSpotParams& params) {
  if (!same_bgr_frames({&laser_on_bgr, &laser_off_bgr})) return std::nullopt;
  cv::Mat on_f, off_f;
  laser_on_bgr.convertTo(on_f, CV_32FC3);
  laser_off_bgr.convertTo(off_f, CV_32FC3);
  return detect_in_difference(laser_on_bgr, on_f, off_f, cv::Mat(), region, params);
}

std::optional<SpotDetection> detect_spot_difference3(const cv::Mat& laser_off_before_bgr,
                                                     const cv::Mat& laser_on_bgr,
                                                     const cv::Mat& laser_off_after_bgr,
                                                     const SpotSearchRegion& region,
                                                     const DifferenceSpotParams& params) {
  if (!same_bgr_frames({&laser_on_bgr, &laser_off_before_bgr, &laser_off_after_bgr}))
    return std::nullopt;
  cv::Mat on_f, before_f, after_f;
  laser_on_bgr.convertTo(on_f, CV_32FC3);
  laser_off_before_bgr.convertTo(before_f, CV_32FC3);
  laser_off_after_bgr.convertTo(after_f, CV_32FC3);
  // The reference is the mean of both laser-off frames (its noise is 1/sqrt(2) of one frame's);
  // their difference is the motion evidence.
  const cv::Mat off_f = 0.5f * (before_f + after_f);
  const cv::Mat off_change = laser_weighted(after_f - before_f);
  return detect_in_difference(laser_on_bgr, on_f, off_f, off_change, region, params);
}

void SpotBackground::update(const cv::Mat& frame_bgr) {
  if (frame_bgr.empty()) return;
  if (mean_.empty() || mean_.size() != frame_bgr.size()) {
    frame_bgr.convertTo(mean_, CV_32FC3);
    return;
  }
  cv::accumulateWeighted(frame_bgr, mean_, rate_);
}

cv::Mat SpotBackground::background_bgr() const {
  cv::Mat out;
  if (!mean_.empty()) mean_.convertTo(out, CV_8UC3);
  return out;
}

}  // namespace ldv::vision
