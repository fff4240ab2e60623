#pragma once
// Synthetic images for the vision tests, drawn with OpenCV: textured backgrounds, a HeNe spot
// (Gaussian, optionally speckled) at a known sub-pixel centre, coloured rectangles with a known
// label map, and moving person-shaped blobs. Test-only stand-ins; the benchmarks use the simulator.
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace ldv::vision::testing {

// Smooth random texture (grey-ish with a colour cast) plus a gradient.
inline cv::Mat textured_background(cv::Size size, cv::RNG& rng, double contrast = 25.0) {
  cv::Mat noise(size, CV_32FC3);
  rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(contrast));
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 3.0);
  noise *= 3.0;
  cv::Mat img(size, CV_32FC3);
  const cv::Scalar base(rng.uniform(60, 140), rng.uniform(60, 140), rng.uniform(60, 140));
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const float g = static_cast<float>(20.0 * x / size.width);
      img.at<cv::Vec3f>(y, x) =
          cv::Vec3f(static_cast<float>(base[0]) + g, static_cast<float>(base[1]) + g,
                    static_cast<float>(base[2]) + g);
    }
  img += noise;
  return img;
}

struct SpotStyle {
  double sigma_px = 1.5;          // beam radius (1/e^2 radius / 2)
  double amplitude = 150.0;       // added red level at the centre
  double speckle_grain_px = 0.0;  // 0 = no speckle; else multiplicative exponential speckle
  double spill = 0.25;            // fraction added to green and blue (bright spots look white)
};

// Adds the spot to a float BGR image. Speckle is a fixed pattern (from rng) in image coordinates.
inline void add_spot(cv::Mat& img_f, double cx, double cy, const SpotStyle& s, cv::RNG& rng) {
  cv::Mat speckle;
  if (s.speckle_grain_px > 0.0) {
    cv::Mat re(img_f.size(), CV_32F), im(img_f.size(), CV_32F);
    rng.fill(re, cv::RNG::NORMAL, 0, 1);
    rng.fill(im, cv::RNG::NORMAL, 0, 1);
    cv::GaussianBlur(re, re, cv::Size(0, 0), s.speckle_grain_px);
    cv::GaussianBlur(im, im, cv::Size(0, 0), s.speckle_grain_px);
    speckle = re.mul(re) + im.mul(im);
    const double m = cv::mean(speckle)[0];
    speckle /= m;  // mean 1, exponential statistics
  }
  const int r = static_cast<int>(std::ceil(4.0 * s.sigma_px)) + 2;
  for (int y = std::max(0, static_cast<int>(cy) - r);
       y < std::min(img_f.rows, static_cast<int>(cy) + r + 1); ++y)
    for (int x = std::max(0, static_cast<int>(cx) - r);
         x < std::min(img_f.cols, static_cast<int>(cx) + r + 1); ++x) {
      const double d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
      double v = s.amplitude * std::exp(-d2 / (2.0 * s.sigma_px * s.sigma_px));
      if (!speckle.empty()) v *= speckle.at<float>(y, x);
      cv::Vec3f& p = img_f.at<cv::Vec3f>(y, x);
      p[2] += static_cast<float>(v);
      p[1] += static_cast<float>(s.spill * v);
      p[0] += static_cast<float>(s.spill * v);
    }
}

// Adds camera noise and quantises to 8 bits.
inline cv::Mat expose(const cv::Mat& img_f, cv::RNG& rng, double noise_sigma = 2.0) {
  cv::Mat n(img_f.size(), CV_32FC3);
  rng.fill(n, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(noise_sigma));
  cv::Mat out;
  cv::Mat(img_f + n).convertTo(out, CV_8UC3);
  return out;
}

// Coloured rectangles on a background; `labels` gets the true region id of each pixel.
struct RectScene {
  cv::Mat bgr;
  cv::Mat labels;  // CV_32S
};

inline RectScene rectangles(cv::Size size, cv::RNG& rng, double noise_sigma = 3.0) {
  RectScene s;
  cv::Mat img(size, CV_32FC3, cv::Scalar(90, 110, 100));
  s.labels = cv::Mat::zeros(size, CV_32S);
  const cv::Scalar colours[] = {{30, 30, 200}, {230, 230, 235}, {180, 150, 240}, {40, 160, 40},
                                {200, 80, 30}, {40, 200, 220},  {120, 40, 120},  {20, 20, 20}};
  int id = 1;
  for (const cv::Scalar& c : colours) {
    const int w = rng.uniform(size.width / 8, size.width / 3);
    const int h = rng.uniform(size.height / 8, size.height / 3);
    const int x = rng.uniform(0, size.width - w), y = rng.uniform(0, size.height - h);
    cv::rectangle(img, cv::Rect(x, y, w, h), c, cv::FILLED);
    s.labels(cv::Rect(x, y, w, h)).setTo(id++);
  }
  // Gentle shading inside every region, as lit surfaces have.
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      img.at<cv::Vec3f>(y, x) += cv::Vec3f::all(static_cast<float>(6.0 * y / size.height));
  s.bgr = expose(img, rng, noise_sigma);
  return s;
}

}  // namespace ldv::vision::testing
