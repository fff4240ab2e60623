#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "ldv/vision/heads.h"
#include "ldv/vision/segmentation.h"
#include "sim_person.h"

namespace ldv::vision {
namespace {

// BGR of the simulator's skin (0.85, 0.64, 0.5) and of its doors' wood (0.45, 0.28, 0.14), lit.
const cv::Scalar kSkin(186, 208, 235), kWood(104, 143, 178);

cv::Mat grey_wall() {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(180, 182, 185));
  cv::Mat noise(img.size(), CV_8UC3);
  cv::setRNGSeed(7);
  cv::randn(noise, 0, 3);
  cv::add(img, noise, img);
  return img;
}

TEST(SkinHeads, AFaceIsAHeadAWoodenDoorAndAPoleAreNot) {
  cv::Mat img = grey_wall();
  cv::rectangle(img, cv::Rect(60, 100, 60, 150), kWood, cv::FILLED);    // a door
  cv::rectangle(img, cv::Rect(402, 60, 3, 200), kWood, cv::FILLED);     // a pole behind the head
  cv::ellipse(img, {405, 180}, {5, 10}, 0, 0, 360, kSkin, cv::FILLED);  // a face, 11 x 21 px
  const auto heads = skin_heads(img);
  ASSERT_EQ(heads.size(), 1u);
  const cv::Rect face(400, 170, 11, 21);
  EXPECT_GE((heads.front() & face).area(), face.area() / 2);
  EXPECT_LE(heads.front().width, 14);
  EXPECT_TRUE(skin_heads(grey_wall()).empty());
  EXPECT_TRUE(skin_heads(cv::Mat()).empty());
}

// A face in front of a brick-red wall, both inside the skin box (the lab's wall, as rendered):
// by pixels they are one blob, far larger than a head, so no head; by the segmentation's
// regions the face is a region of its own. A far head, a few pixels wide, is left to the pixels.
TEST(SkinHeads, AFaceAgainstABrickWallIsFoundByItsRegion) {
  const cv::Scalar brick(130, 146, 190), face(170, 191, 213);
  cv::Mat img = grey_wall();
  cv::rectangle(img, cv::Rect(0, 40, 640, 200), brick, cv::FILLED);
  cv::ellipse(img, {300, 140}, {20, 24}, 0, 0, 360, face, cv::FILLED);
  // A thin skin-toned piece, 9 x 19 px: under the regions' smallest side, the pixel test's.
  cv::ellipse(img, {500, 360}, {4, 9}, 0, 0, 360, face, cv::FILLED);
  cv::Mat noise(img.size(), CV_8UC3);
  cv::randn(noise, 0, 2);
  cv::add(img, noise, img);
  const cv::Rect truth(280, 116, 41, 49);
  for (const cv::Rect& h : skin_heads(img)) EXPECT_LT((h & truth).area(), h.area() / 2) << h;
  const Segmentation seg = segment_fast(img);
  HeadParams any_side;
  any_side.min_region_side_px = 0;
  EXPECT_EQ(skin_heads(seg, any_side).size(), 2u);  // the thin piece is a region of its own
  const auto heads = skin_heads(seg);
  ASSERT_EQ(heads.size(), 1u);
  EXPECT_GE(double((heads.front() & truth).area()) / (heads.front() | truth).area(), 0.8)
      << heads.front();
}

// The followed person of the corridor scene, in the wide view aimed at them: their head is found
// on the head of their true box (the top eighth of a person's height).
TEST(SkinHeads, TheCorridorsPersonsHeadIsFoundOnTopOfThem) {
  const auto seen = testing::sim_person("corridor");
  ASSERT_TRUE(seen.has_value());
  const cv::Mat& frame = seen->frame;
  const cv::Rect person = seen->truth;
  ASSERT_GT(person.height, 40);
  const cv::Rect head_band(person.x, person.y, person.width, person.height / 8 + 2);
  bool found = false;
  for (const cv::Rect& h : skin_heads(frame))
    found = found || (h & head_band).area() >= h.area() / 2;
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace ldv::vision
