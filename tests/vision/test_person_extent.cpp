#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "ldv/vision/person_extent.h"
#include "ldv/vision/segmentation.h"
#include "sim_person.h"

namespace ldv::vision {
namespace {

double iou(const cv::Rect& a, const cv::Rect& b) {
  return double((a & b).area()) / double((a | b).area());
}

// What a moving-target detector boxes of somebody standing still: part of their torso.
TEST(PersonExtent, APartOfATorsoGrowsToTheWholePerson) {
  const auto p = testing::sim_person("lab");  // standing, seen whole in the wide view
  ASSERT_TRUE(p.has_value());
  ASSERT_GT(p->truth.height, 150);
  const cv::Rect torso(p->truth.x + p->truth.width / 3, p->truth.y + p->truth.height / 4,
                       p->truth.width / 3, p->truth.height / 3);
  const Segmentation seg = segment_fast(p->frame);
  const cv::Rect whole = person_extent(seg, torso);
  EXPECT_GE(iou(whole, p->truth), 0.85) << whole << " against " << p->truth;
  // Given the whole person, it barely grows.
  EXPECT_GE(iou(person_extent(seg, p->truth), p->truth), 0.9);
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
