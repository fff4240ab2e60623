#include <gtest/gtest.h>

#include "ldv/control/person_view.h"

namespace ldv::control {
namespace {

CameraPose camera(double f_px, double pan_rad = 0.0) {
  CameraPose cam;
  cam.intrinsics.fx_px = cam.intrinsics.fy_px = f_px;
  cam.intrinsics.cx_px = 320;
  cam.intrinsics.cy_px = 240;
  cam.intrinsics.width_px = 640;
  cam.intrinsics.height_px = 480;
  cam.pan_rad = pan_rad;
  return cam;
}

TEST(PersonView, BoxesTouchingTheBorderAreCut) {
  const PersonView p = person_view({100, 300, 50, 180}, camera(800));
  EXPECT_TRUE(p.cut_bottom);
  EXPECT_FALSE(p.cut_top || p.cut_left || p.cut_right);
  const PersonView q = person_view({1, 2, 50, 100}, camera(800));
  EXPECT_TRUE(q.cut_left && q.cut_top);
}

TEST(PersonView, AFragmentGrowsToTheKnownSizeBothWays) {
  // A 50 x 140 px piece of a person known to be 70 x 280 px: it could be any part of them.
  const cv::Rect grown = at_least_size_of({300, 150, 50, 140}, {0, 0, 70, 280}, {640, 480});
  EXPECT_EQ(grown, cv::Rect(cv::Point(280, 10), cv::Point(370, 430)));
  // Already as large: unchanged; grown past the image: clipped to it.
  EXPECT_EQ(at_least_size_of({300, 150, 80, 300}, {0, 0, 70, 280}, {640, 480}),
            cv::Rect(300, 150, 80, 300));
  EXPECT_EQ(at_least_size_of({10, 100, 20, 100}, {0, 0, 70, 280}, {640, 480}),
            cv::Rect(cv::Point(0, 0), cv::Point(80, 380)));
}

TEST(PersonView, NoSmallerThanMapsTheKnownViewThroughTheZoom) {
  // Seen 60 x 240 px in the wide view; twice the focal length now, centred on them.
  const PersonView wide = person_view({290, 120, 60, 240}, camera(800));
  const PersonView mapped = map_person(wide, camera(1600));
  EXPECT_NEAR(mapped.box.width, 120, 2);
  EXPECT_NEAR(mapped.box.height, 480, 2);
  const PersonView track = person_view({300, 100, 40, 100}, camera(800));
  const PersonView p = no_smaller_than(track, wide);
  EXPECT_GE(p.box.width, 60);
  EXPECT_GE(p.box.height, 240);
  EXPECT_TRUE(p.box.contains({310, 150}));
}

TEST(PersonView, ACutBoxKeepsOutEverythingPastItsBorderAndHasNoNearBound) {
  const KeepOutZone whole = person_zone(person_view({300, 100, 60, 240}, camera(800)));
  EXPECT_GT(whole.near_m, 0.0);
  EXPECT_LT(whole.rect_px.y1_px, 480);
  const KeepOutZone cut = person_zone(person_view({300, 240, 60, 240}, camera(800)));
  EXPECT_EQ(cut.near_m, 0.0);
  EXPECT_GT(cut.rect_px.y1_px, 1e4);
  // At least 0.35 of the height wide, whatever the box's width.
  const KeepOutZone thin = person_zone(person_view({300, 100, 10, 240}, camera(800)));
  EXPECT_GE(thin.rect_px.x1_px - thin.rect_px.x0_px, 0.35 * 240);
}

// A box no taller than 1.3 x its width is no whole person: its height gives no near bound.
TEST(PersonView, AFragmentNotShapedLikeAPersonHasNoNearBound) {
  EXPECT_GT(person_zone(person_view({300, 100, 60, 80}, camera(800))).near_m, 0.0);
  EXPECT_EQ(person_zone(person_view({300, 100, 98, 74}, camera(800))).near_m, 0.0);
  EXPECT_EQ(person_zone(person_view({300, 100, 70, 90}, camera(800))).near_m, 0.0);
}

// A box grown past what was seen of the person (vision::person_extent) keeps the far bound of
// the height that was seen: the growth may have taken in a piece of wall above them.
TEST(PersonView, AGrownBoxKeepsTheFarBoundOfTheHeightSeen) {
  PersonView grown = person_view({300, 100, 60, 240}, camera(800));
  const KeepOutZone own = person_zone(grown);
  grown.far_bound_height_px = 120;
  const KeepOutZone kept = person_zone(grown);
  EXPECT_DOUBLE_EQ(kept.far_m, 2.0 * own.far_m);
  EXPECT_DOUBLE_EQ(kept.near_m, own.near_m);  // the near bound is the grown box's: nearer
  grown.far_bound_height_px = 400;            // never from more than the box itself
  EXPECT_DOUBLE_EQ(person_zone(grown).far_m, own.far_m);
}

TEST(PersonView, ASliverOfSomebodyHasHeadRoomAboveIt) {
  // Shaped like a person: the zone starts a margin above the box.
  const KeepOutZone whole = person_zone(person_view({300, 100, 90, 250}, camera(800)));
  EXPECT_GT(whole.rect_px.y0_px, 100 - 40.0);
  // Under 0.3 x as wide as tall: 0.3 x its height more above it, the rest as before.
  const KeepOutZone sliver = person_zone(person_view({300, 100, 34, 250}, camera(800)));
  const KeepOutZone like = person_zone(person_view({300, 100, 80, 250}, camera(800)));
  EXPECT_DOUBLE_EQ(sliver.rect_px.y0_px, like.rect_px.y0_px - 0.3 * 250);
  EXPECT_DOUBLE_EQ(sliver.rect_px.y1_px, like.rect_px.y1_px);
  EXPECT_DOUBLE_EQ(sliver.near_m, like.near_m);
}

TEST(PersonView, BelowAPersonTheirLegsAndTheFloorAreKeptOutAtAnyNearerRange) {
  std::vector<KeepOutZone> zones;
  add_person_zones(person_view({300, 100, 60, 240}, camera(800)), zones);
  ASSERT_EQ(zones.size(), 2u);
  const KeepOutZone& body = zones[0];
  const KeepOutZone& below = zones[1];
  EXPECT_DOUBLE_EQ(below.rect_px.y0_px, body.rect_px.y1_px);
  EXPECT_GT(below.rect_px.y1_px, 1e4);
  EXPECT_DOUBLE_EQ(below.rect_px.x0_px, body.rect_px.x0_px);
  EXPECT_DOUBLE_EQ(below.rect_px.x1_px, body.rect_px.x1_px);
  EXPECT_EQ(below.near_m, 0.0);
  EXPECT_DOUBLE_EQ(below.far_m, body.far_m);
  // Cut by the bottom: one zone, open downwards already.
  zones.clear();
  add_person_zones(person_view({300, 240, 60, 240}, camera(800)), zones);
  EXPECT_EQ(zones.size(), 1u);
}

}  // namespace
}  // namespace ldv::control
