#include <gtest/gtest.h>

#include <memory>
#include <opencv2/imgproc.hpp>

#include "ldv/geometry/pointing.h"
#include "ldv/sim/render.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/truth.h"
#include "ldv/sim/world.h"
#include "ldv/vision/person_extent.h"
#include "ldv/vision/segmentation.h"

namespace ldv::vision {
namespace {

double iou(const cv::Rect& a, const cv::Rect& b) {
  return double((a & b).area()) / double((a | b).area());
}

// The lab's person, standing, seen whole in the wide view aimed at them.
struct LabPerson {
  cv::Mat frame;
  cv::Rect truth;
};

LabPerson lab_person() {
  auto world = std::make_shared<sim::World>(sim::load_scene(sim::scene_path("lab")), 1);
  sim::Renderer renderer(world);
  const sim::Truth truth(world);
  const auto people = truth.people(0.0);
  EXPECT_FALSE(people.empty());
  const geom::RigExtrinsics rig = truth.rig_extrinsics();
  const Eigen::Vector3d mid = 0.5 * (people.front().head_world + people.front().feet_world);
  const Eigen::Vector3d dir = (truth.to_ldv(mid) - rig.camera_t_in_ldv_m).normalized();
  const auto pt = geom::solve_pan_tilt_for_vector(rig.camera_r0, Eigen::Vector3d::UnitZ(), dir, {});
  EXPECT_TRUE(pt.has_value());
  sim::CameraView view;
  view.pan_rad = pt->pan_rad;
  view.tilt_rad = pt->tilt_rad;
  LabPerson out;
  out.frame = renderer.render(view);
  const auto boxes = truth.person_boxes(view);
  EXPECT_FALSE(boxes.empty());
  if (!boxes.empty()) out.truth = boxes.front().box;
  return out;
}

// What a moving-target detector boxes of somebody standing still: part of their torso.
TEST(PersonExtent, APartOfATorsoGrowsToTheWholePerson) {
  const LabPerson p = lab_person();
  ASSERT_GT(p.truth.height, 150);
  const cv::Rect torso(p.truth.x + p.truth.width / 3, p.truth.y + p.truth.height / 4,
                       p.truth.width / 3, p.truth.height / 3);
  const Segmentation seg = segment_fast(p.frame);
  const cv::Rect whole = person_extent(seg, torso);
  EXPECT_GE(iou(whole, p.truth), 0.85) << whole << " against " << p.truth;
  // The box it was given, exactly, stays as it is.
  EXPECT_GE(iou(person_extent(seg, p.truth), p.truth), 0.9);
}

// A box on a wall, with nobody in it, takes none of the wall: the wall is far wider than a
// person of the box's height could be.
TEST(PersonExtent, ABoxOnAWallStaysAsItIs) {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(170, 180, 190));
  cv::rectangle(img, cv::Rect(0, 300, 640, 180), cv::Scalar(90, 120, 90), cv::FILLED);  // floor
  const Segmentation seg = segment_fast(img);
  const cv::Rect box(300, 100, 40, 120);
  EXPECT_EQ(person_extent(seg, box), box);
  EXPECT_TRUE(person_extent(seg, cv::Rect(700, 10, 20, 20)).empty());  // outside the image
  EXPECT_EQ(person_extent(Segmentation{}, box), box);                  // nothing to grow by
}

}  // namespace
}  // namespace ldv::vision
