#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "ldv/vision/spot.h"
#include "synthetic.h"

namespace ldv::vision {
namespace {

using testing::add_spot;
using testing::expose;
using testing::SpotStyle;
using testing::textured_background;

const cv::Size kSize(320, 240);

struct Trial {
  double rms_px = 0.0;
  double max_px = 0.0;
  int detected = 0;
  int n = 0;
  double mean_uncertainty_px = 0.0;
};

// Random sub-pixel spot positions on fresh backgrounds; laser-on and laser-off frames differ in
// their camera noise, as two real exposures do.
Trial run_difference(const SpotStyle& style, int n, std::uint64_t seed, double noise = 2.0,
                     bool three_frames = false) {
  cv::RNG rng(seed);
  Trial t;
  double sum2 = 0.0, sum_u = 0.0;
  for (int i = 0; i < n; ++i) {
    const cv::Mat bg = textured_background(kSize, rng);
    const double cx = rng.uniform(40.0, kSize.width - 40.0);
    const double cy = rng.uniform(40.0, kSize.height - 40.0);
    cv::Mat on_f = bg.clone();
    add_spot(on_f, cx, cy, style, rng);
    const cv::Mat on = expose(on_f, rng, noise), off = expose(bg, rng, noise);
    const auto d = three_frames ? detect_spot_difference3(off, on, expose(bg, rng, noise), {})
                                : detect_spot_difference(on, off, {});
    ++t.n;
    if (!d) continue;
    ++t.detected;
    const double e = (d->pixel - Eigen::Vector2d(cx, cy)).norm();
    sum2 += e * e;
    sum_u += d->uncertainty_px;
    t.max_px = std::max(t.max_px, e);
  }
  if (t.detected > 0) {
    t.rms_px = std::sqrt(sum2 / t.detected);
    t.mean_uncertainty_px = sum_u / t.detected;
  }
  return t;
}

TEST(DifferenceSpot, FocusedSpotIsSubPixel) {
  const Trial t = run_difference({1.5, 150.0, 0.0, 0.25}, 30, 11);
  EXPECT_EQ(t.detected, t.n);
  EXPECT_LT(t.rms_px, 0.05) << "max " << t.max_px;
  EXPECT_GT(t.mean_uncertainty_px, 0.0);
  EXPECT_LT(t.mean_uncertainty_px, 0.2);
}

TEST(DifferenceSpot, DefocusedFaintSpot) {
  const Trial t = run_difference({5.0, 40.0, 0.0, 0.1}, 30, 12);
  EXPECT_EQ(t.detected, t.n);
  EXPECT_LT(t.rms_px, 0.15) << "max " << t.max_px;
}

TEST(DifferenceSpot, SpeckledSpotMergesBlobs) {
  // Speckle moves the intensity centre away from the beam centre; the error stays a fraction of
  // the beam radius and the reported uncertainty grows with it.
  const Trial t = run_difference({4.0, 120.0, 1.2, 0.2}, 30, 13);
  const Trial clean = run_difference({4.0, 120.0, 0.0, 0.2}, 30, 13);
  EXPECT_EQ(t.detected, t.n);
  EXPECT_LT(t.rms_px, 0.35 * 4.0) << "max " << t.max_px;
  EXPECT_GT(t.mean_uncertainty_px, clean.mean_uncertainty_px);
  std::printf("speckled rms %.3f (clean %.3f), uncertainty %.3f (clean %.3f)\n", t.rms_px,
              clean.rms_px, t.mean_uncertainty_px, clean.mean_uncertainty_px);
}

TEST(DifferenceSpot, SaturatedSpotStaysCentred) {
  const Trial t = run_difference({2.5, 600.0, 0.0, 0.5}, 20, 14);
  EXPECT_EQ(t.detected, t.n);
  EXPECT_LT(t.rms_px, 0.1) << "max " << t.max_px;
}

TEST(DifferenceSpot, NoSpotIsReportedAsNoSpot) {
  cv::RNG rng(21);
  int false_detections = 0;
  for (int i = 0; i < 60; ++i) {
    const cv::Mat bg = textured_background(kSize, rng);
    if (detect_spot_difference(expose(bg, rng, 2.0), expose(bg, rng, 2.0), {})) ++false_detections;
  }
  EXPECT_EQ(false_detections, 0);
}

TEST(DifferenceSpot, GreySceneChangeIsNotASpot) {
  cv::RNG rng(22);
  int false_detections = 0;
  for (int i = 0; i < 20; ++i) {
    const cv::Mat bg = textured_background(kSize, rng);
    cv::Mat moved = bg.clone();
    cv::circle(moved, cv::Point(rng.uniform(50, 270), rng.uniform(50, 190)), 6,
               cv::Scalar::all(rng.uniform(0, 1) ? 230 : 20), cv::FILLED);
    if (detect_spot_difference(expose(moved, rng), expose(bg, rng), {})) ++false_detections;
  }
  EXPECT_EQ(false_detections, 0);
}

TEST(DifferenceSpot, EpipolarBandIgnoresSpotsOffTheRay) {
  cv::RNG rng(23);
  const cv::Mat bg = textured_background(kSize, rng);
  cv::Mat on_f = bg.clone();
  add_spot(on_f, 60.3, 60.7, {1.5, 200.0, 0.0, 0.2}, rng);   // brighter, off the ray
  add_spot(on_f, 200.6, 150.2, {1.5, 80.0, 0.0, 0.2}, rng);  // on the ray
  const cv::Mat on = expose(on_f, rng), off = expose(bg, rng);
  SpotSearchRegion ray;
  for (int i = 0; i <= 10; ++i) ray.epipolar.emplace_back(150.0 + 10.0 * i, 140.0 + 2.0 * i);
  const auto d = detect_spot_difference(on, off, ray);
  ASSERT_TRUE(d);
  EXPECT_NEAR(d->pixel.x(), 200.6, 0.2);
  EXPECT_NEAR(d->pixel.y(), 150.2, 0.2);
  const auto whole = detect_spot_difference(on, off, {});
  ASSERT_TRUE(whole);
  EXPECT_NEAR(whole->pixel.x(), 60.3, 0.2);
  // A ray that passes neither spot finds nothing.
  SpotSearchRegion empty_ray;
  empty_ray.epipolar = {{20.0, 220.0}, {300.0, 220.0}};
  EXPECT_FALSE(detect_spot_difference(on, off, empty_ray));
}

TEST(SpotSearchRegion, MaskCoversSeedDiscAndBand) {
  SpotSearchRegion r;
  EXPECT_EQ(cv::countNonZero(r.mask(kSize)), kSize.area());
  r.seed = Eigen::Vector2d(100, 100);
  r.seed_radius_px = 10;
  const int disc = cv::countNonZero(r.mask(kSize));
  EXPECT_NEAR(disc, 3.14159 * 100, 40);
  r.seed.reset();
  r.epipolar = {{10, 50}, {110, 50}};
  r.epipolar_half_width_px = 3;
  const cv::Mat band = r.mask(kSize);
  EXPECT_EQ(band.at<std::uint8_t>(50, 60), 255);
  EXPECT_EQ(band.at<std::uint8_t>(52, 60), 255);
  EXPECT_EQ(band.at<std::uint8_t>(60, 60), 0);
}

TEST(SpotBackground, AveragesTowardsTheStaticScene) {
  cv::RNG rng(24);
  const cv::Mat bg = textured_background(kSize, rng);
  SpotBackground model(0.2);
  for (int i = 0; i < 40; ++i) model.update(expose(bg, rng, 3.0));
  ASSERT_TRUE(model.ready());
  cv::Mat bg8;
  bg.convertTo(bg8, CV_8UC3);
  cv::Mat diff;
  cv::absdiff(model.background_bgr(), bg8, diff);
  EXPECT_LT(cv::mean(diff)[0], 1.5);
  cv::Mat on_f = bg.clone();
  add_spot(on_f, 150.4, 100.6, {2.0, 120.0, 0.0, 0.2}, rng);
  const auto d = detect_spot_difference(expose(on_f, rng, 3.0), model.background_bgr(), {});
  ASSERT_TRUE(d);
  EXPECT_NEAR(d->pixel.x(), 150.4, 0.15);
  EXPECT_NEAR(d->pixel.y(), 100.6, 0.15);
}

// The paper's detector: seeds within 10 px of the spot, as in Table 3.
TEST(PaperSpot, SeedsNearTheSpotAgree) {
  cv::RNG rng(31);
  for (double sigma : {1.5, 4.0}) {
    const cv::Mat bg = textured_background(kSize, rng, 10.0);
    cv::Mat on_f = bg.clone();
    const double cx = 160.3, cy = 120.8;
    add_spot(on_f, cx, cy, {sigma, 160.0, 0.0, 0.2}, rng);
    const cv::Mat frame = expose(on_f, rng);
    double sx = 0, sy = 0, sxx = 0, syy = 0;
    int n = 0;
    for (int k = 0; k < 6; ++k) {
      SpotSearchRegion click;
      const double a = rng.uniform(0.0, 6.283), r = rng.uniform(0.0, std::min(10.0, 2.0 * sigma));
      click.seed = Eigen::Vector2d(cx + r * std::cos(a), cy + r * std::sin(a));
      const auto d = detect_spot_paper(frame, click);
      ASSERT_TRUE(d) << "sigma " << sigma << " click " << k;
      EXPECT_LT((d->pixel - Eigen::Vector2d(cx, cy)).norm(), 0.6) << "sigma " << sigma;
      sx += d->pixel.x();
      sy += d->pixel.y();
      sxx += d->pixel.x() * d->pixel.x();
      syy += d->pixel.y() * d->pixel.y();
      ++n;
    }
    const double std_x = std::sqrt(std::max(0.0, sxx / n - (sx / n) * (sx / n)));
    const double std_y = std::sqrt(std::max(0.0, syy / n - (sy / n) * (sy / n)));
    EXPECT_LT(std_x, 0.5) << "sigma " << sigma;
    EXPECT_LT(std_y, 0.5) << "sigma " << sigma;
  }
}

// A bright spot on a light wall: the red channel clips at 255 while green and blue keep rising
// (as on rendered corridor frames). The clipped core still counts as laser light.
TEST(DifferenceSpot, RedClippedSpotOnLightWallIsFound) {
  cv::RNG rng(41);
  cv::Mat bg(kSize, CV_32FC3, cv::Scalar(185, 195, 230));
  int found = 0;
  double max_err = 0.0;
  for (int i = 0; i < 10; ++i) {
    const double cx = rng.uniform(60.0, 260.0), cy = rng.uniform(60.0, 180.0);
    cv::Mat on_f = bg.clone();
    add_spot(on_f, cx, cy, {1.3, 400.0, 0.0, 0.18}, rng);
    const auto d = detect_spot_difference(expose(on_f, rng), expose(bg, rng), {});
    if (!d) continue;
    ++found;
    max_err = std::max(max_err, (d->pixel - Eigen::Vector2d(cx, cy)).norm());
  }
  EXPECT_EQ(found, 10);
  EXPECT_LT(max_err, 0.3);
}

// Something that moved between the two frames (a grey or even a reddish edge shifting) darkens
// pixels beside the ones it brightens: not a spot. A real spot beside it is still found.
TEST(DifferenceSpot, MovingEdgeIsNotASpotAndDoesNotHideOne) {
  cv::RNG rng(42);
  cv::Mat off_f(kSize, CV_32FC3, cv::Scalar(120, 120, 120));
  cv::Mat on_f = off_f.clone();
  // A reddish bar (a sleeve) 12 px wide that moved 4 px to the right.
  cv::rectangle(off_f, cv::Rect(100, 60, 12, 40), cv::Scalar(60, 60, 200), cv::FILLED);
  cv::rectangle(on_f, cv::Rect(104, 60, 12, 40), cv::Scalar(60, 60, 200), cv::FILLED);
  EXPECT_FALSE(detect_spot_difference(expose(on_f, rng), expose(off_f, rng), {}));
  add_spot(on_f, 200.3, 150.6, {1.3, 60.0, 0.0, 0.18}, rng);
  const auto d = detect_spot_difference(expose(on_f, rng), expose(off_f, rng), {});
  ASSERT_TRUE(d);
  EXPECT_LT((d->pixel - Eigen::Vector2d(200.3, 150.6)).norm(), 0.3);
}

// Three frames (laser off, on, off) on a static scene: as accurate as the pair, and the faint
// spot gains from the averaged laser-off reference.
TEST(DifferenceSpot3, StaticSceneSpotsAreSubPixel) {
  const Trial focused = run_difference({1.5, 150.0, 0.0, 0.25}, 30, 11, 2.0, true);
  EXPECT_EQ(focused.detected, focused.n);
  EXPECT_LT(focused.rms_px, 0.05) << "max " << focused.max_px;
  const Trial faint = run_difference({5.0, 40.0, 0.0, 0.1}, 30, 12, 2.0, true);
  EXPECT_EQ(faint.detected, faint.n);
  EXPECT_LT(faint.rms_px, 0.15) << "max " << faint.max_px;
  const Trial saturated = run_difference({2.5, 600.0, 0.0, 0.5}, 20, 14, 2.0, true);
  EXPECT_EQ(saturated.detected, saturated.n);
  EXPECT_LT(saturated.rms_px, 0.1) << "max " << saturated.max_px;
}

TEST(DifferenceSpot3, NoSpotInThreeLaserOffFrames) {
  cv::RNG rng(25);
  int false_detections = 0;
  for (int i = 0; i < 40; ++i) {
    const cv::Mat bg = textured_background(kSize, rng);
    if (detect_spot_difference3(expose(bg, rng), expose(bg, rng), expose(bg, rng), {}))
      ++false_detections;
  }
  EXPECT_EQ(false_detections, 0);
}

TEST(DifferenceSpot3, RejectsMismatchedFrames) {
  const cv::Mat a(kSize, CV_8UC3, cv::Scalar::all(100));
  const cv::Mat b(cv::Size(160, 120), CV_8UC3, cv::Scalar::all(100));
  EXPECT_FALSE(detect_spot_difference3(a, a, b, {}));
  EXPECT_FALSE(detect_spot_difference3(cv::Mat(), a, a, {}));
}

// A red sleeve walking right, 4 px a frame, over a background whose part behind it has the same
// laser-weighted brightness (R + (G + B) / 2) as the sleeve: its leading edge turns red and
// brighter, its trailing edge does not darken. One off/on pair cannot tell that from the laser
// (the two-frame detector takes it, over the dimmer real spot); the second laser-off frame shows
// the sleeve moving on, and the three-frame detector rejects it and finds the spot.
TEST(DifferenceSpot3, RedObjectMovingOverMatchingBackgroundIsNotTheSpot) {
  cv::RNG rng(43);
  auto frame_with_sleeve = [&](int x) {
    cv::Mat f(kSize, CV_32FC3, cv::Scalar(100, 100, 100));                           // ahead
    f(cv::Rect(0, 0, 110, kSize.height)).setTo(cv::Scalar(90, 90, 180));             // behind
    cv::rectangle(f, cv::Rect(x, 60, 12, 40), cv::Scalar(40, 40, 230), cv::FILLED);  // sleeve
    return f;
  };
  const cv::Mat off_before = frame_with_sleeve(100), off_after = frame_with_sleeve(108);
  cv::Mat on_f = frame_with_sleeve(104);
  const cv::Mat no_spot = expose(on_f, rng);
  const Eigen::Vector2d spot(220.3, 170.6);
  add_spot(on_f, spot.x(), spot.y(), {1.3, 40.0, 0.0, 0.18}, rng);
  const cv::Mat before = expose(off_before, rng), on = expose(on_f, rng),
                after = expose(off_after, rng);

  const auto pair = detect_spot_difference(on, before, {});
  ASSERT_TRUE(pair);
  EXPECT_GT((pair->pixel - spot).norm(), 50.0)
      << "the pair found the spot at (" << pair->pixel.x() << ", " << pair->pixel.y()
      << "): the scene no longer shows the two-frame limitation";
  const auto triple = detect_spot_difference3(before, on, after, {});
  ASSERT_TRUE(triple);
  EXPECT_LT((triple->pixel - spot).norm(), 0.3)
      << "found (" << triple->pixel.x() << ", " << triple->pixel.y() << ")";
  // Without the laser, the same walk is no spot.
  EXPECT_FALSE(detect_spot_difference3(before, no_spot, after, {}));
  EXPECT_TRUE(detect_spot_difference(no_spot, before, {}));
}

TEST(PaperSpot, AutomaticSeedOnEpipolarBand) {
  cv::RNG rng(32);
  const cv::Mat bg = textured_background(kSize, rng, 10.0);
  cv::Mat on_f = bg.clone();
  add_spot(on_f, 100.5, 80.5, {2.0, 160.0, 0.0, 0.2}, rng);
  SpotSearchRegion ray;
  ray.epipolar = {{50.0, 70.0}, {150.0, 90.0}};
  const auto d = detect_spot_paper(expose(on_f, rng), ray);
  ASSERT_TRUE(d);
  EXPECT_LT((d->pixel - Eigen::Vector2d(100.5, 80.5)).norm(), 0.6);
}

TEST(PaperSpot, NoRedMeansNoSpot) {
  cv::RNG rng(33);
  const cv::Mat bg = textured_background(kSize, rng, 10.0);
  SpotSearchRegion click;
  click.seed = Eigen::Vector2d(100, 100);
  EXPECT_FALSE(detect_spot_paper(expose(bg, rng), click));
  EXPECT_FALSE(detect_spot_paper(expose(bg, rng), {}));
}

}  // namespace
}  // namespace ldv::vision
