// Moving-target detection on the simulator's rendered corridor walk (not the synthetic blobs of
// test_targets.cpp): the person stands at the start, is learnt into the background during
// warm-up and found by the appearance cue, then walks off at about 3.2 s while the background
// still holds their picture. The simulator's truth is only read here, by the test.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <vector>

#include "ldv/geometry/pointing.h"
#include "ldv/sim/render.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/truth.h"
#include "ldv/sim/world.h"
#include "ldv/vision/targets.h"

namespace ldv::vision {
namespace {

struct WalkFrames {
  std::vector<cv::Mat> frames;
  std::vector<cv::Rect> truth;  // the (one) person's true box per frame
};

// The corridor walk at 15 fps from start_s, camera still and aimed at the person (as in ldv-bench
// targets). Seed 3 is the benchmark's tuning seed, where the walk-off errors were diagnosed.
WalkFrames render_walk(std::uint64_t seed, double start_s, int frames) {
  auto world = std::make_shared<sim::World>(sim::load_scene(sim::scene_path("corridor")), seed);
  sim::Renderer renderer(world);
  sim::Truth truth(world);
  sim::CameraView view;
  const auto people0 = truth.people(0.0);
  if (!people0.empty()) {
    const geom::RigExtrinsics rig = truth.rig_extrinsics();
    Eigen::Vector3d mid = Eigen::Vector3d::Zero();
    for (const auto& p : people0) mid += 0.5 * (p.head_world + p.feet_world);
    mid /= static_cast<double>(people0.size());
    const Eigen::Vector3d dir = (truth.to_ldv(mid) - rig.camera_t_in_ldv_m).normalized();
    if (auto pt =
            geom::solve_pan_tilt_for_vector(rig.camera_r0, Eigen::Vector3d::UnitZ(), dir, {})) {
      view.pan_rad = pt->pan_rad;
      view.tilt_rad = pt->tilt_rad;
    }
  }
  WalkFrames w;
  for (int k = 0; k < frames; ++k) {
    view.time_s = start_s + k / 15.0;
    sim::RenderOptions ro;
    ro.frame_index = static_cast<std::uint64_t>(k);
    w.frames.push_back(renderer.render(view, ro));
    const auto boxes = truth.person_boxes(view);
    w.truth.push_back(boxes.empty() ? cv::Rect() : boxes.front().box);
  }
  return w;
}

struct WalkScore {
  int frames = 0, matched = 0;
  double mean_iou = 0.0;
};

// Scores frames [from, end): a frame is matched when a reported track has IoU >= 0.5 with the
// true box (the benchmark's rule).
WalkScore score(const WalkFrames& w, const TargetParams& params, int from) {
  TargetDetector det(params);
  WalkScore s;
  for (std::size_t k = 0; k < w.frames.size(); ++k) {
    const auto tracks = det.update(w.frames[k]);
    if (static_cast<int>(k) < from || w.truth[k].empty()) continue;
    double best = 0.0;
    for (const Track& t : tracks) best = std::max(best, box_iou(t.box, w.truth[k]));
    ++s.frames;
    s.matched += best >= 0.5 ? 1 : 0;
    s.mean_iou += best;
  }
  if (s.frames > 0) s.mean_iou /= s.frames;
  return s;
}

TEST(TargetsWalk, PersonWalkingOffTheirLearntPictureKeepsATightBox) {
  // 2.0-5.4 s: standing (learnt during warm-up), walking off at ~3.2 s, standing again from
  // ~4.8 s.
  const WalkFrames w = render_walk(3, 2.0, 52);
  const int from = 15;  // 3.0 s: just before the first step
  const WalkScore ours = score(w, {}, from);
  TargetParams fg_only;
  fg_only.use_motion_extent = false;  // the boxes of the foreground blobs (session 4)
  const WalkScore before = score(w, fg_only, from);
  std::printf(
      "frames %d: motion extent matched %d (mean IoU %.3f), foreground blobs only %d "
      "(mean IoU %.3f)\n",
      ours.frames, ours.matched, ours.mean_iou, before.matched, before.mean_iou);
  ASSERT_GT(ours.frames, 30);  // the person is in view throughout
  EXPECT_EQ(ours.matched, ours.frames) << "mean IoU " << ours.mean_iou;
  EXPECT_GT(ours.mean_iou, 0.7);
  // The ghost joined to the walking person made the old boxes too wide for IoU 0.5.
  EXPECT_LT(before.matched, ours.matched - 5);
}

}  // namespace
}  // namespace ldv::vision
