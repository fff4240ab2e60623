#include <gtest/gtest.h>

#include <numeric>
#include <opencv2/imgproc.hpp>

#include "ldv/vision/segmentation.h"
#include "ldv/vision/surfaces.h"
#include "synthetic.h"

namespace ldv::vision {
namespace {

const cv::Size kSize(320, 240);

TEST(SegmentationMetrics, AdjustedRandIndexOfIdenticalAndRelabelledPartitions) {
  cv::RNG rng(41);
  const auto scene = testing::rectangles(kSize, rng);
  EXPECT_DOUBLE_EQ(adjusted_rand_index(scene.labels, scene.labels), 1.0);
  cv::Mat permuted = scene.labels * 7 + 3;
  EXPECT_NEAR(adjusted_rand_index(permuted, scene.labels), 1.0, 1e-12);
  // Random labels agree only by chance.
  cv::Mat random(kSize, CV_32S);
  rng.fill(random, cv::RNG::UNIFORM, 0, 9);
  EXPECT_NEAR(adjusted_rand_index(random, scene.labels), 0.0, 0.01);
  // One region for everything: no better than chance either.
  EXPECT_NEAR(adjusted_rand_index(cv::Mat::zeros(kSize, CV_32S), scene.labels), 0.0, 1e-9);
}

TEST(SegmentationMetrics, BoundaryRecall) {
  cv::RNG rng(42);
  const auto scene = testing::rectangles(kSize, rng);
  EXPECT_DOUBLE_EQ(boundary_recall(scene.labels, scene.labels, 0), 1.0);
  EXPECT_DOUBLE_EQ(boundary_recall(cv::Mat::zeros(kSize, CV_32S), scene.labels, 2), 0.0);
  // Shifted by one pixel: found within a 2 px tolerance, not within 0.
  cv::Mat shifted;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 1, 0, 1, 0);
  cv::warpAffine(scene.labels, shifted, m, kSize, cv::INTER_NEAREST, cv::BORDER_REPLICATE);
  EXPECT_GT(boundary_recall(shifted, scene.labels, 2), 0.99);
  EXPECT_LT(boundary_recall(shifted, scene.labels, 0), 0.6);
}

TEST(SegmentationMetrics, RelabelCompact) {
  cv::Mat l = (cv::Mat_<int>(2, 3) << 5, 5, 9, -1, 9, 5);
  EXPECT_EQ(relabel_compact(l), 3);
  EXPECT_EQ(l.at<int>(0, 0), 0);
  EXPECT_EQ(l.at<int>(0, 2), 1);
  EXPECT_EQ(l.at<int>(1, 0), 2);
  EXPECT_EQ(l.at<int>(1, 2), 0);
}

void expect_consistent(const Segmentation& seg, const cv::Mat& bgr) {
  ASSERT_EQ(seg.labels.size(), bgr.size());
  ASSERT_EQ(seg.labels.type(), CV_32S);
  double lo = 0, hi = 0;
  cv::minMaxLoc(seg.labels, &lo, &hi);
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(static_cast<std::size_t>(hi) + 1, seg.regions.size());
  int total = 0;
  for (const Region& r : seg.regions) total += r.area_px;
  EXPECT_EQ(total, bgr.size().area());
}

TEST(Segmentation, BothRecoverColouredRectangles) {
  cv::RNG rng(43);
  const auto scene = testing::rectangles(kSize, rng);
  const Segmentation base = segment_baseline(scene.bgr);
  const Segmentation fast = segment_fast(scene.bgr);
  expect_consistent(base, scene.bgr);
  expect_consistent(fast, scene.bgr);
  const double ari_base = adjusted_rand_index(base.labels, scene.labels);
  const double ari_fast = adjusted_rand_index(fast.labels, scene.labels);
  const double br_base = boundary_recall(base.labels, scene.labels, 2);
  const double br_fast = boundary_recall(fast.labels, scene.labels, 2);
  std::printf("baseline ARI %.4f BR %.3f regions %zu | fast ARI %.4f BR %.3f regions %zu\n",
              ari_base, br_base, base.regions.size(), ari_fast, br_fast, fast.regions.size());
  EXPECT_GT(ari_base, 0.95);
  EXPECT_GT(ari_fast, 0.95);
  EXPECT_GT(br_fast, 0.9);
  EXPECT_GT(br_base, 0.9);
}

TEST(Segmentation, FastMatchesOnTexturedFrame) {
  // Rectangles over a textured (noisy) background: the background may split, the rectangles
  // must not merge with it.
  cv::RNG rng(44);
  auto scene = testing::rectangles(kSize, rng, 6.0);
  const Segmentation fast = segment_fast(scene.bgr);
  const Segmentation base = segment_baseline(scene.bgr);
  const double ari_fast = adjusted_rand_index(fast.labels, scene.labels);
  const double ari_base = adjusted_rand_index(base.labels, scene.labels);
  std::printf("noisy: baseline ARI %.4f | fast ARI %.4f\n", ari_base, ari_fast);
  EXPECT_GT(ari_fast, 0.9);
  EXPECT_GT(ari_fast, 0.95 * ari_base);
}

// Smoothness is the mean interior |Sobel x| + |Sobel y| of OpenCV's grey image; describe_regions
// computes both inline (no cvtColor / Sobel dispatch). Checked against OpenCV's own functions:
// OpenCV's vectorised grey conversion rounds a few pixels one level differently, so the means
// agree to about 1e-4, not bit for bit.
TEST(Segmentation, SmoothnessMatchesOpenCvSobel) {
  cv::RNG rng(61);
  const testing::RectScene scene = testing::rectangles(kSize, rng, 6.0);
  const std::vector<Region> regions = describe_regions(scene.bgr, scene.labels, 1 << 30);
  cv::Mat grey, gx, gy;
  cv::cvtColor(scene.bgr, grey, cv::COLOR_BGR2GRAY);
  cv::Sobel(grey, gx, CV_16S, 1, 0);
  cv::Sobel(grey, gy, CV_16S, 0, 1);
  std::vector<double> grad(regions.size(), 0.0);
  std::vector<int> n(regions.size(), 0);
  const cv::Mat& l = scene.labels;
  for (int y = 1; y + 1 < l.rows; ++y)
    for (int x = 1; x + 1 < l.cols; ++x) {
      const int id = l.at<int>(y, x);
      if (l.at<int>(y - 1, x) != id || l.at<int>(y + 1, x) != id || l.at<int>(y, x - 1) != id ||
          l.at<int>(y, x + 1) != id)
        continue;
      grad[static_cast<std::size_t>(id)] +=
          (std::abs(gx.at<short>(y, x)) + std::abs(gy.at<short>(y, x))) / 8.0;
      ++n[static_cast<std::size_t>(id)];
    }
  for (std::size_t i = 0; i < regions.size(); ++i) {
    if (n[i] == 0) continue;
    const double expected = 1.0 / (1.0 + grad[i] / n[i] / 4.0);
    EXPECT_NEAR(regions[i].smoothness, expected, 2e-4) << "region " << i;
  }
}

TEST(Segmentation, RegionStatisticsDescribeColour) {
  const cv::Size size(200, 100);
  cv::Mat img(size, CV_8UC3, cv::Scalar(40, 160, 40));             // green
  img(cv::Rect(0, 0, 100, 100)).setTo(cv::Scalar(30, 30, 210));    // red
  img(cv::Rect(150, 0, 50, 50)).setTo(cv::Scalar(235, 235, 235));  // white
  cv::Mat labels(size, CV_32S, cv::Scalar(1));
  labels(cv::Rect(0, 0, 100, 100)).setTo(0);
  labels(cv::Rect(150, 0, 50, 50)).setTo(2);
  const auto regions = describe_regions(img, labels, 100);
  ASSERT_EQ(regions.size(), 3u);
  const Region& red = regions[0];
  const Region& green = regions[1];
  const Region& white = regions[2];
  EXPECT_EQ(red.area_px, 10000);
  EXPECT_EQ(white.area_px, 2500);
  EXPECT_EQ(red.bbox, cv::Rect(0, 0, 100, 100));
  EXPECT_NEAR(red.centroid_px.x(), 49.5, 1e-9);
  EXPECT_GT(red.redness, 0.6);
  EXPECT_LT(green.redness, 0.01);
  EXPECT_GT(white.whiteness, 0.85);
  EXPECT_LT(red.whiteness, 0.2);
  EXPECT_GT(red.red_reflectance, green.red_reflectance);
  EXPECT_GT(white.red_reflectance, green.red_reflectance);
  EXPECT_NEAR(red.smoothness, 1.0, 1e-9);
  EXPECT_GE(red.outline.size(), 4u);
  EXPECT_GT(red.mean_lab[1], 40.0);  // a* strongly positive
}

TEST(Surfaces, NearThePersonNotOnThemAndRedBeforeGreen) {
  // Left half red wall, right half green wall, a grey door far away; person in the middle.
  const cv::Size size(320, 240);
  cv::Mat img(size, CV_8UC3, cv::Scalar(40, 150, 40));
  img(cv::Rect(0, 0, 160, 240)).setTo(cv::Scalar(40, 40, 200));
  cv::Mat labels(size, CV_32S, cv::Scalar(1));
  labels(cv::Rect(0, 0, 160, 240)).setTo(0);
  const cv::Rect person(140, 100, 40, 100);
  img(person).setTo(cv::Scalar(200, 60, 60));
  labels(person).setTo(2);
  Segmentation seg;
  seg.labels = labels;
  seg.regions = describe_regions(img, labels, 100);
  const auto cands = rank_surfaces(seg, {person});
  ASSERT_EQ(cands.size(), 2u);
  EXPECT_EQ(cands[0].region_id, 0);  // red beats green of equal size
  EXPECT_EQ(cands[1].region_id, 1);
  for (const auto& c : cands) {
    const cv::Point aim(static_cast<int>(c.aim_px.x()), static_cast<int>(c.aim_px.y()));
    EXPECT_EQ(labels.at<int>(aim), c.region_id);
    EXPECT_FALSE(person.contains(aim));
    EXPECT_GT(c.clearance_px, 10.0);
  }
  // Without a person everything qualifies, the person-coloured region included.
  EXPECT_EQ(rank_surfaces(seg, {}).size(), 3u);
}

TEST(Surfaces, FarRegionsAreDropped) {
  const cv::Size size(640, 120);
  cv::Mat img(size, CV_8UC3, cv::Scalar(200, 200, 200));
  cv::Mat labels(size, CV_32S, cv::Scalar(0));
  labels(cv::Rect(400, 0, 240, 120)).setTo(1);
  img(cv::Rect(400, 0, 240, 120)).setTo(cv::Scalar(30, 30, 220));
  Segmentation seg;
  seg.labels = labels;
  seg.regions = describe_regions(img, labels, 100);
  SurfaceParams p;
  p.max_distance_person_heights = 1.0;
  const auto cands = rank_surfaces(seg, {cv::Rect(20, 40, 20, 40)}, p);
  ASSERT_EQ(cands.size(), 1u);
  EXPECT_EQ(cands[0].region_id, 0);
  EXPECT_LE(cands[0].distance_to_person_px, 40.0);
}

}  // namespace
}  // namespace ldv::vision
