// Rendering: the spot's geometry (centroid within 0.1 px of the projected true hit), focus
// dependence, speckle, the person, the surface-id map, and determinism for a seed.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <set>

#include "ldv/sim/render.h"
#include "ldv/sim/truth.h"
#include "test_world_support.h"
#if __has_include("ldv/sim/ldv_model.h")
#include "ldv/sim/ldv_model.h"
#endif

namespace ldv::sim {
namespace {

using nlohmann::json;

int best_step(const World& w, double distance_m) {
#if __has_include("ldv/sim/ldv_model.h")
  return int(std::lround(true_best_focus_step(distance_m, w.scene().ldv_focus_table)));
#else
  (void)w;
  return int(std::lround(geom::FocusLaw{}.step_for_distance(distance_m)));
#endif
}

RenderOptions clean() {
  RenderOptions o;
  o.noise = false;
  o.speckle = false;
  return o;
}

// Intensity centroid of the red channel's difference between two renders.
Eigen::Vector2d red_centroid(const cv::Mat& on, const cv::Mat& off, double* total = nullptr) {
  double sx = 0, sy = 0, s = 0;
  for (int y = 0; y < on.rows; ++y)
    for (int x = 0; x < on.cols; ++x) {
      const double d = double(on.at<cv::Vec3b>(y, x)[2]) - double(off.at<cv::Vec3b>(y, x)[2]);
      if (d <= 0) continue;
      sx += d * x;
      sy += d * y;
      s += d;
    }
  if (total) *total = s;
  return s > 0 ? Eigen::Vector2d(sx / s, sy / s) : Eigen::Vector2d(-1, -1);
}

TEST(WorldRender, FocusedSpotCentroidIsTheProjectedHitWithinATenthOfAPixel) {
  auto w = test::make_world(test::wall_scene_json(10.0, 0.25));
  Truth truth(w);
  Renderer r(w);
  struct Case {
    Eigen::Vector3d target;
    int zoom;
    Eigen::Vector2d cam_offset_deg;  // camera not centred on the spot: distortion matters
  };
  const std::vector<Case> cases = {{{0.0, -1.2, 10.0}, 0, {4.0, -3.0}},
                                   {{-0.8, -1.6, 10.0}, 0, {-6.0, 5.0}},
                                   {{0.5, -0.9, 10.0}, 3000, {0.5, 0.3}},
                                   {{0.2, -1.3, 10.0}, 8000, {0.05, -0.04}},
                                   {{-0.3, -1.1, 10.0}, 14000, {0.008, 0.006}}};
  for (const auto& c : cases) {
    const geom::PanTilt pt = test::aim_ptu(*w, c.target);
    geom::PanTilt cam = test::aim_camera(*w, c.target);
    CameraView view{cam.pan_rad + geom::deg_to_rad(c.cam_offset_deg.x()),
                    cam.tilt_rad + geom::deg_to_rad(c.cam_offset_deg.y()), c.zoom, 0.0};
    const SpotTruth st = truth.spot(view, pt.pan_rad, pt.tilt_rad);
    ASSERT_TRUE(st.visible) << c.target.transpose();
    RenderOptions on = clean();
    on.beam = BeamState{pt, false, true, best_step(*w, st.hit.distance_m)};
    RenderOptions off = on;
    off.beam->laser_on = false;
    const cv::Mat a = r.render(view, on);
    EXPECT_TRUE(r.last_spot().drawn);
    const cv::Mat b = r.render(view, off);
    double energy = 0;
    const Eigen::Vector2d c_px = red_centroid(a, b, &energy);
    EXPECT_GT(energy, 50.0);
    EXPECT_LT((c_px - st.pixel).norm(), 0.1)
        << "zoom " << c.zoom << ": centroid " << c_px.transpose() << " vs true "
        << st.pixel.transpose();
  }
}

TEST(WorldRender, DefocusedSpotIsLargerAndDimmer) {
  auto w = test::make_world(test::wall_scene_json(10.0, 0.25));
  Renderer r(w);
  const Eigen::Vector3d target(0.0, -1.2, 10.0);
  const geom::PanTilt pt = test::aim_ptu(*w, target);
  const geom::PanTilt cam = test::aim_camera(*w, target);
  const CameraView view{cam.pan_rad, cam.tilt_rad, 12000, 0.0};
  const int best = best_step(*w, w->trace_beam(pt.pan_rad, pt.tilt_rad, 0).distance_m);
  double last_radius = 0, last_peak = 1e300;
  for (int off : {0, 10, 40, 150}) {
    RenderOptions o = clean();
    o.beam = BeamState{pt, false, true, best + off};
    (void)r.render(view, o);
    const SpotRender& s = r.last_spot();
    ASSERT_TRUE(s.drawn);
    EXPECT_GT(s.radius_px, last_radius) << "offset " << off;
    EXPECT_LT(s.peak, last_peak) << "offset " << off;
    last_radius = s.radius_px;
    last_peak = s.peak;
  }
}

// Local maxima of the red excess inside the spot.
int count_blobs(const cv::Mat& on, const cv::Mat& off, const Eigen::Vector2d& c, double radius) {
  cv::Mat d(on.rows, on.cols, CV_32F, cv::Scalar(0));
  for (int y = 0; y < on.rows; ++y)
    for (int x = 0; x < on.cols; ++x)
      d.at<float>(y, x) = float(on.at<cv::Vec3b>(y, x)[2]) - float(off.at<cv::Vec3b>(y, x)[2]);
  int n = 0;
  for (int y = std::max(1, int(c.y() - radius)); y < std::min(on.rows - 1, int(c.y() + radius));
       ++y)
    for (int x = std::max(1, int(c.x() - radius)); x < std::min(on.cols - 1, int(c.x() + radius));
         ++x) {
      const float v = d.at<float>(y, x);
      if (v < 8) continue;
      bool peak = true;
      for (int dy = -1; dy <= 1 && peak; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if ((dx || dy) && d.at<float>(y + dy, x + dx) >= v) peak = false;
      n += peak;
    }
  return n;
}

TEST(WorldRender, SpeckleShowsSeveralBlobsAndChangesWhenTheSpotMoves) {
  auto w = test::make_world(test::wall_scene_json(30.0, 0.2));
  Renderer r(w);
  const Eigen::Vector3d target(0.0, -1.2, 30.0);
  const geom::PanTilt pt = test::aim_ptu(*w, target);
  const geom::PanTilt cam = test::aim_camera(*w, target);
  const CameraView view{cam.pan_rad, cam.tilt_rad, 16384, 0.0};
  const int best = best_step(*w, w->trace_beam(pt.pan_rad, pt.tilt_rad, 0).distance_m);
  RenderOptions o;
  o.noise = false;
  // Defocused far enough that the blobs resolve without clipping: the spot's peak irradiance is
  // its power over its area, so a spot a few mm across saturates the camera at any zoom.
  o.beam = BeamState{pt, false, true, best + 150};
  const cv::Mat a = r.render(view, o);
  const SpotRender s = r.last_spot();
  RenderOptions dark = o;
  dark.beam->laser_on = false;
  const cv::Mat bg = r.render(view, dark);
  const int blobs = count_blobs(a, bg, s.pixel, 2 * s.radius_px);
  EXPECT_GE(blobs, 3) << "radius " << s.radius_px;
  // Same spot: same pattern. Moved by over a spot diameter: a different one.
  EXPECT_EQ(cv::norm(a, r.render(view, o), cv::NORM_L1), 0.0);
  RenderOptions moved = o;
  const double step = 1.5 * s.spot_diameter_m / s.hit.distance_m;  // beam angle: a new cell
  moved.beam->ptu.tilt_rad += step;
  const cv::Mat b = r.render(view, moved);
  const SpotRender s2 = r.last_spot();
  // Compare the patterns relative to each spot's own centre.
  const int h = int(std::ceil(1.5 * s.radius_px));
  const cv::Rect ra(int(std::lround(s.pixel.x())) - h, int(std::lround(s.pixel.y())) - h, 2 * h + 1,
                    2 * h + 1);
  const cv::Rect rb(int(std::lround(s2.pixel.x())) - h, int(std::lround(s2.pixel.y())) - h,
                    2 * h + 1, 2 * h + 1);
  const cv::Rect img(0, 0, a.cols, a.rows);
  ASSERT_EQ((ra & img), ra);
  ASSERT_EQ((rb & img), rb);
  const double diff = cv::norm(a(ra), b(rb), cv::NORM_L1);
  EXPECT_GT(diff, 0.2 * cv::norm(a(ra), bg(ra), cv::NORM_L1));
}

TEST(WorldRender, PersonIsRenderedWhereTheIdMapSaysAndInItsColours) {
  auto w = std::make_shared<World>(load_scene(scene_path("corridor")), 3);
  Truth truth(w);
  Renderer r(w);
  const PersonState p = w->people_at(7.0).at(0);
  const geom::PanTilt cam = test::aim_camera(*w, p.head_world + Eigen::Vector3d(0, 0.6, 0));
  const CameraView view{cam.pan_rad, cam.tilt_rad, 5000, 7.0};
  RenderOptions with = clean(), without = clean();
  without.draw_people = false;
  with.draw_spot = without.draw_spot = false;
  const cv::Mat a = r.render(view, with);
  const cv::Mat b = r.render(view, without);
  const cv::Mat ids = truth.surface_id_map(view);
  const auto boxes = truth.person_boxes(view);
  ASSERT_EQ(boxes.size(), 1u);
  ASSERT_GT(boxes[0].pixels, 2000);
  int changed_on_person = 0, changed_elsewhere = 0;
  double red = 0, blue = 0;
  int shirt = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      const bool person = ids.at<int>(y, x) == kPersonIdBase + 0;
      const bool changed = a.at<cv::Vec3b>(y, x) != b.at<cv::Vec3b>(y, x);
      if (person) {
        EXPECT_TRUE(boxes[0].box.contains(cv::Point(x, y)));
        changed_on_person += changed;
        // The upper half of the box is the red shirt (and the head).
        if (y < boxes[0].box.y + boxes[0].box.height / 2 &&
            y > boxes[0].box.y + boxes[0].box.height / 5) {
          red += a.at<cv::Vec3b>(y, x)[2];
          blue += a.at<cv::Vec3b>(y, x)[0];
          ++shirt;
        }
      } else {
        changed_elsewhere += changed;
      }
    }
  EXPECT_GT(changed_on_person, 0.95 * boxes[0].pixels);
  EXPECT_EQ(changed_elsewhere, 0);
  ASSERT_GT(shirt, 0);
  EXPECT_GT(red / shirt, 1.8 * blue / shirt)
      << "shirt mean R " << red / shirt << " B " << blue / shirt;
}

TEST(WorldRender, SurfaceIdMapAgreesWithRayCasts) {
  auto w = std::make_shared<World>(load_scene(scene_path("corridor")), 3);
  Truth truth(w);
  const CameraView view{geom::deg_to_rad(-1.0), geom::deg_to_rad(0.5), 2500, 7.0};
  const cv::Mat ids = truth.surface_id_map(view);
  const geom::Intrinsics k = w->intrinsics_at_zoom(view.zoom_position);
  const geom::Rigid3 wc = w->world_from_camera(view.pan_rad, view.tilt_rad);
  int agree = 0, total = 0;
  std::set<int> seen;
  for (int y = 3; y < ids.rows; y += 13)
    for (int x = 5; x < ids.cols; x += 17) {
      const Eigen::Vector3d d = wc.rotation * geom::unproject(k, Eigen::Vector2d(x, y));
      const auto hit = w->cast_ray(wc.translation, d, view.time_s);
      const int id = hit ? hit->id : kNoSurface;
      agree += id == ids.at<int>(y, x);
      seen.insert(id);
      ++total;
    }
  EXPECT_GE(agree, int(0.99 * total)) << agree << " of " << total;
  EXPECT_GE(seen.size(), 4u);
}

TEST(WorldRender, DeterministicForASeed) {
  auto w1 = std::make_shared<World>(load_scene(scene_path("corridor")), 11);
  auto w2 = std::make_shared<World>(load_scene(scene_path("corridor")), 11);
  auto w3 = std::make_shared<World>(load_scene(scene_path("corridor")), 12);
  const CameraView view{0.0, 0.0, 0, 4.0};
  RenderOptions o;
  o.frame_index = 5;
  for (auto* w : {w1.get(), w2.get(), w3.get()}) w->set_beam_state(0.0, 0.0, true, 2800, 0.0);
  Renderer r1(w1), r2(w2), r3(w3);
  const cv::Mat a = r1.render(view, o), b = r2.render(view, o), c = r3.render(view, o);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.0);  // other noise
  o.frame_index = 6;
  EXPECT_GT(cv::norm(a, r1.render(view, o), cv::NORM_L1), 0.0);  // noise changes per frame
  EXPECT_EQ(a.cols, 640);
  EXPECT_EQ(a.rows, 480);
  EXPECT_EQ(a.type(), CV_8UC3);
}

}  // namespace
}  // namespace ldv::sim
