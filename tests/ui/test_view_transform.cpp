#include <gtest/gtest.h>

#include "ldv/ui/view_transform.h"

namespace ldv::ui {
namespace {

ViewTransform make_view() {
  ViewTransform v;
  v.set_canvas({10, 50}, {800, 500});
  v.set_image(960, 540);
  return v;
}

TEST(ViewTransform, FitsTheWholeImageAtZoomOne) {
  const ViewTransform v = make_view();
  // 800/960 < 500/540: width-limited, picture centred vertically.
  EXPECT_DOUBLE_EQ(v.scale(), 800.0 / 960.0);
  const Vec2 tl = v.to_screen({0, 0}), br = v.to_screen({960, 540});
  EXPECT_NEAR(tl.x, 10, 1e-9);
  EXPECT_NEAR(br.x, 810, 1e-9);
  EXPECT_NEAR(0.5 * (tl.y + br.y), 50 + 250, 1e-9);
}

TEST(ViewTransform, ScreenAndImageRoundTrip) {
  ViewTransform v = make_view();
  v.set_zoom(3.0, {300, 200});
  for (const Vec2 p : {Vec2{300, 200}, Vec2{250.5, 180.25}, Vec2{410, 260}}) {
    const Vec2 q = v.to_image(v.to_screen(p));
    EXPECT_NEAR(q.x, p.x, 1e-9);
    EXPECT_NEAR(q.y, p.y, 1e-9);
  }
}

TEST(ViewTransform, ZoomKeepsThePointUnderTheCursor) {
  ViewTransform v = make_view();
  const Vec2 cursor{500, 300};
  const Vec2 before = v.to_image(cursor);
  v.zoom_about(cursor, 2.0);
  const Vec2 after = v.to_image(cursor);
  EXPECT_DOUBLE_EQ(v.zoom(), 2.0);
  EXPECT_NEAR(after.x, before.x, 1e-9);
  EXPECT_NEAR(after.y, before.y, 1e-9);
}

TEST(ViewTransform, ZoomAndPanStayInsideTheImage) {
  ViewTransform v = make_view();
  v.zoom_about({10, 50}, 100.0);
  EXPECT_DOUBLE_EQ(v.zoom(), ViewTransform::kMaxZoom);
  v.pan_by({1e6, 1e6});  // drag far right/down: the left/top edge stops at the canvas edge
  EXPECT_NEAR(v.to_screen({0, 0}).x, 10, 1e-9);
  EXPECT_NEAR(v.to_screen({0, 0}).y, 50, 1e-9);
  v.zoom_about({400, 300}, 1e-3);
  EXPECT_DOUBLE_EQ(v.zoom(), 1.0);
  EXPECT_NEAR(v.center().x, 480, 1e-9);
}

TEST(ViewTransform, ShowsOnlyThePicturePart) {
  const ViewTransform v = make_view();
  EXPECT_TRUE(v.shows(v.to_screen({480, 270})));
  EXPECT_FALSE(v.shows({400, 55}));   // letterbox band above the picture
  EXPECT_FALSE(v.shows({900, 300}));  // outside the canvas
}

}  // namespace
}  // namespace ldv::ui
