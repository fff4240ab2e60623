#include <gtest/gtest.h>

#include <map>
#include <opencv2/imgproc.hpp>

#include "ldv/vision/targets.h"
#include "synthetic.h"

namespace ldv::vision {
namespace {

const cv::Size kSize(320, 240);

struct Walker {
  cv::Point2d start;
  double speed_px;  // per frame, along x
  cv::Scalar shirt;
};

cv::Rect draw_walker(cv::Mat& img_f, const Walker& w, int frame) {
  const int x = static_cast<int>(std::lround(w.start.x + w.speed_px * frame));
  const int y = static_cast<int>(w.start.y);
  const cv::Rect body(x, y + 10, 18, 26), legs(x + 2, y + 36, 14, 22);
  cv::rectangle(img_f, body, w.shirt, cv::FILLED);
  cv::rectangle(img_f, legs, cv::Scalar(60, 40, 30), cv::FILLED);
  cv::circle(img_f, cv::Point(x + 9, y + 5), 5, cv::Scalar(120, 150, 200), cv::FILLED);
  return cv::Rect(x, y, 18, 58);
}

TEST(Targets, BoxIou) {
  EXPECT_DOUBLE_EQ(box_iou({0, 0, 10, 10}, {0, 0, 10, 10}), 1.0);
  EXPECT_DOUBLE_EQ(box_iou({0, 0, 10, 10}, {5, 0, 10, 10}), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(box_iou({0, 0, 10, 10}, {20, 20, 5, 5}), 0.0);
}

TEST(Targets, BlobsMergeSplitPersonAndDropSpecks) {
  cv::Mat fg = cv::Mat::zeros(kSize, CV_8U);
  cv::rectangle(fg, cv::Rect(50, 50, 20, 25), cv::Scalar(255), cv::FILLED);    // torso
  cv::rectangle(fg, cv::Rect(52, 79, 16, 25), cv::Scalar(255), cv::FILLED);    // legs, 4 px gap
  cv::rectangle(fg, cv::Rect(200, 50, 3, 3), cv::Scalar(255), cv::FILLED);     // speck (laser)
  cv::rectangle(fg, cv::Rect(150, 150, 30, 30), cv::Scalar(127), cv::FILLED);  // a shadow
  const auto blobs = foreground_blobs(fg, 150, 6);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_EQ(blobs[0], cv::Rect(50, 50, 20, 54));
}

TEST(Targets, TwoWalkersKeepTheirIds) {
  cv::RNG rng(51);
  const cv::Mat bg = testing::textured_background(kSize, rng, 15.0);
  const std::vector<Walker> walkers = {{{20, 60}, 2.0, {30, 30, 200}},
                                       {{280, 150}, -2.5, {200, 180, 60}}};
  TargetDetector det;
  std::map<int, std::map<int, int>> ids_per_walker;  // walker -> track id -> frames
  int tp = 0, fp = 0, fn = 0;
  for (int f = 0; f < 90; ++f) {
    cv::Mat img_f = bg.clone();
    std::vector<cv::Rect> truth;
    for (const Walker& w : walkers) truth.push_back(draw_walker(img_f, w, f));
    const auto tracks = det.update(testing::expose(img_f, rng, 2.0));
    // Warm-up: the walkers are in view from frame 0, so MOG2 first learns them into the
    // background; until their own ghost is unlearnt (~20 frames at 2 px/frame) boxes are partial.
    if (f < 20) continue;
    std::vector<bool> used(tracks.size(), false);
    for (std::size_t i = 0; i < truth.size(); ++i) {
      int best = -1;
      double best_iou = 0.5;
      for (std::size_t t = 0; t < tracks.size(); ++t) {
        const double iou = box_iou(truth[i], tracks[t].box);
        if (!used[t] && iou >= best_iou) {
          best_iou = iou;
          best = static_cast<int>(t);
        }
      }
      if (best < 0) {
        ++fn;
        continue;
      }
      used[static_cast<std::size_t>(best)] = true;
      ++tp;
      ++ids_per_walker[static_cast<int>(i)][tracks[static_cast<std::size_t>(best)].id];
      EXPECT_EQ(tracks[static_cast<std::size_t>(best)].kind, TargetKind::person);
    }
    for (bool u : used) fp += u ? 0 : 1;
  }
  const double precision = tp / std::max(1.0, static_cast<double>(tp + fp));
  const double recall = tp / std::max(1.0, static_cast<double>(tp + fn));
  EXPECT_GT(precision, 0.95) << "tp " << tp << " fp " << fp;
  EXPECT_GT(recall, 0.95) << "tp " << tp << " fn " << fn;
  ASSERT_EQ(ids_per_walker.size(), 2u);
  EXPECT_EQ(ids_per_walker[0].size(), 1u);
  EXPECT_EQ(ids_per_walker[1].size(), 1u);
  EXPECT_NE(ids_per_walker[0].begin()->first, ids_per_walker[1].begin()->first);
}

// Walks, stands still for 60 frames, walks on; returns the fraction of frames (after warm-up)
// in which a reported track matches the walker at IoU 0.5, and the number of distinct ids.
std::pair<double, std::size_t> pause_and_go(const TargetParams& params, std::uint64_t seed) {
  cv::RNG rng(seed);
  const cv::Mat bg = testing::textured_background(kSize, rng, 15.0);
  TargetDetector det(params);
  const Walker w{{20, 60}, 3.0, {30, 30, 200}};
  int matched = 0, frames = 0;
  std::map<int, int> ids;
  for (int f = 0; f < 120; ++f) {
    const int pos = f < 30 ? f : (f < 90 ? 30 : f - 60);
    cv::Mat img_f = bg.clone();
    const cv::Rect truth = draw_walker(img_f, w, pos);
    const auto tracks = det.update(testing::expose(img_f, rng, 2.0));
    if (f < 20) continue;
    ++frames;
    for (const Track& t : tracks) {
      if (box_iou(t.box, truth) >= 0.5) {
        ++matched;
        ++ids[t.id];
        break;
      }
    }
  }
  return {static_cast<double>(matched) / frames, ids.size()};
}

TEST(Targets, PausedPersonStaysDetected) {
  const auto [recall, ids] = pause_and_go({}, 54);
  EXPECT_GT(recall, 0.95);
  EXPECT_EQ(ids, 1u);
}

TEST(Targets, Mog2BackendLosesThePausedWalker) {
  TargetParams p;
  p.background = BackgroundKind::mog2;
  const auto [mog_recall, mog_ids] = pause_and_go(p, 55);
  const auto [sel_recall, sel_ids] = pause_and_go({}, 55);
  // MOG2 learns the standing walker into the background within about a second, so it sees the
  // walking parts only; the selective model keeps the whole pause.
  EXPECT_GT(mog_recall, 0.2);
  EXPECT_GT(sel_recall, mog_recall + 0.2);
  std::printf("recall mog2 %.3f (%zu ids), selective %.3f (%zu ids)\n", mog_recall, mog_ids,
              sel_recall, sel_ids);
}

TEST(Targets, StaticSceneHasNoTargets) {
  cv::RNG rng(52);
  const cv::Mat bg = testing::textured_background(kSize, rng, 15.0);
  TargetDetector det;
  std::size_t reported = 0;
  for (int f = 0; f < 40; ++f) reported += det.update(testing::expose(bg, rng, 2.5)).size();
  EXPECT_EQ(reported, 0u);
}

TEST(Targets, ResetForgetsTracks) {
  cv::RNG rng(53);
  const cv::Mat bg = testing::textured_background(kSize, rng, 15.0);
  TargetDetector det;
  const Walker w{{20, 60}, 3.0, {30, 30, 200}};
  std::vector<Track> last;
  for (int f = 0; f < 30; ++f) {
    cv::Mat img_f = bg.clone();
    draw_walker(img_f, w, f);
    last = det.update(testing::expose(img_f, rng, 2.0));
  }
  ASSERT_EQ(last.size(), 1u);
  det.reset();
  EXPECT_TRUE(det.all_tracks().empty());
  cv::Mat img_f = bg.clone();
  draw_walker(img_f, w, 31);
  EXPECT_TRUE(det.update(testing::expose(img_f, rng, 2.0)).empty());
}

}  // namespace
}  // namespace ldv::vision
