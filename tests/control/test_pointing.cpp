#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <random>

#include "ldv/control/pointing.h"
#include "synthetic_plant.h"

namespace ldv::control {
namespace {

using test::Panel;
using test::SyntheticPlant;

CameraPose test_camera() {
  CameraPose cam;
  cam.intrinsics.fx_px = cam.intrinsics.fy_px = 3000.0;
  return cam;
}

std::vector<Panel> corridor_panels() {
  return {{30.0, -3.0, 3.0, -6.0, 6.0},   // back wall
          {22.0, -0.5, 1.0, -0.5, 2.0}};  // a box face 8 m in front of it
}

struct Stats {
  int cases = 0, converged = 0;
  std::vector<int> iterations;
  double worst_error_px = 0;
};

// Random destinations on what the camera sees; the spot starts on another random point (often
// the other surface: a depth jump).
Stats run_model(const geom::RigExtrinsics& true_rig, const geom::RigExtrinsics& calib_rig, int n,
                unsigned seed) {
  auto clock = std::make_shared<FastClock>();
  const CameraPose cam = test_camera();
  SyntheticPlant plant(clock, true_rig, cam, corridor_panels(), seed);
  geom::RigCalibration calib;
  calib.extrinsics = calib_rig;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(20, 620), uy(20, 460);
  Stats st;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d start_px(ux(rng), uy(rng)), dest(ux(rng), uy(rng));
    const auto p0 = plant.seen_at(start_px);
    const auto pd = plant.seen_at(dest);
    if (!p0 || !pd) continue;
    const auto start = geom::point_beam_at(true_rig, *p0);
    if (!start) {
      ADD_FAILURE() << "no PTU angles for the start point";
      continue;
    }
    plant.set_ptu(start->ptu);
    PointingRequest req;
    req.camera = cam;
    req.destination_px = dest;
    req.range_guess_m = (*p0 - true_rig.camera_t_in_ldv_m).norm();
    req.near_m = 5;
    req.far_m = 100;
    const auto out = point_model(plant, calib, *clock, req);
    ++st.cases;
    st.iterations.push_back(out.iterations);
    if (out.converged) {
      ++st.converged;
      // Against truth, not the noisy detection the algorithm saw.
      const auto truth = plant.true_spot_px(plant.ptu());
      if (!truth) {
        ADD_FAILURE() << "converged spot not visible in truth";
        continue;
      }
      st.worst_error_px = std::max(st.worst_error_px, (*truth - dest).norm());
    } else {
      // Misses are reported, not hidden: destinations next to a depth edge can put the beam where
      // the camera cannot see it.
      std::cout << "case " << i << " did not converge: " << out.status.to_string() << " ("
                << out.note << "), iterations " << out.iterations << ", last error "
                << out.final_error_px << "\n";
    }
  }
  return st;
}

int median(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

TEST(ModelPointing, ConvergesAcrossDepthJumpsWithExactCalibration) {
  const auto rig = test::nominal_rig();
  const Stats st = run_model(rig, rig, 120, 3);
  ASSERT_GT(st.cases, 80);
  EXPECT_GE(st.converged, 0.95 * st.cases) << "of " << st.cases;
  EXPECT_LE(median(st.iterations), 3);
  EXPECT_LE(st.worst_error_px, 1.5) << "1 px tolerance on a detection with 0.2 px noise";
}

TEST(ModelPointing, AbsorbsASmallCalibrationError) {
  const auto truth = test::nominal_rig();
  auto calib = truth;
  calib.camera_r0 = calib.camera_r0 * geom::rotation_from_axis_angle<double>(
                                          Eigen::Vector3d(0.0005, -0.0008, 0.0003));
  calib.ptu_t_in_ldv_m += Eigen::Vector3d(0.003, -0.002, 0.004);
  const Stats st = run_model(truth, calib, 60, 5);
  EXPECT_GE(st.converged, 0.95 * st.cases) << "of " << st.cases;
  EXPECT_LE(median(st.iterations), 4);
}

TEST(ModelPointing, ReportsWhenTheDestinationCannotBeReached) {
  const auto rig = test::nominal_rig();
  auto clock = std::make_shared<FastClock>();
  const CameraPose cam = test_camera();
  // Only the box: the destination pixel looks past it into nothing.
  SyntheticPlant plant(clock, rig, cam, {{22.0, -0.5, 1.0, -0.5, 2.0}}, 1);
  geom::RigCalibration calib;
  calib.extrinsics = rig;
  const auto p0 = plant.seen_at({320, 240});
  ASSERT_TRUE(p0.has_value());
  plant.set_ptu(geom::point_beam_at(rig, *p0)->ptu);
  PointingRequest req;
  req.camera = cam;
  req.destination_px = {30, 30};
  req.range_guess_m = 22;
  const auto out = point_model(plant, calib, *clock, req);
  EXPECT_FALSE(out.converged);
  EXPECT_FALSE(out.status.ok());
  EXPECT_LE(out.iterations, 8);
}

// A caller that takes any spot on the back wall stops at the first spot landing there, short of
// the destination, with an ok status; one that takes nothing gets the usual convergence.
TEST(ModelPointing, StopsOnASpotTheCallerAccepts) {
  const auto rig = test::nominal_rig();
  auto clock = std::make_shared<FastClock>();
  const CameraPose cam = test_camera();
  SyntheticPlant plant(clock, rig, cam, corridor_panels(), 2);
  geom::RigCalibration calib;
  calib.extrinsics = rig;
  const Eigen::Vector2d dest(500, 400);  // on the back wall, clear of the box
  const auto pd = plant.seen_at(dest);
  ASSERT_TRUE(pd.has_value());
  PointingRequest req;
  req.camera = cam;
  req.destination_px = dest;
  req.range_guess_m = 15;  // half the wall's range: the first spot lands well off the destination
  req.near_m = 5;
  req.far_m = 100;
  int offered = 0;
  req.accept_spot = [&](const Eigen::Vector2d&, const geom::Triangulation& t) {
    ++offered;
    return std::abs(t.distance_m - 30.0) < 1.5;  // on the back wall
  };
  plant.set_ptu(geom::point_beam_at(rig, *plant.seen_at({320, 240}))->ptu);
  const auto taken = point_model(plant, calib, *clock, req);
  EXPECT_TRUE(taken.status.ok()) << taken.status.to_string();
  EXPECT_TRUE(taken.accepted);
  EXPECT_FALSE(taken.converged);
  EXPECT_EQ(taken.iterations, offered);
  ASSERT_TRUE(taken.spot.has_value());
  EXPECT_NEAR(taken.spot->distance_m, 30.0, 1.5);
  EXPECT_GT(taken.final_error_px, 1.0) << "stopped short of the destination";

  req.accept_spot = [](const Eigen::Vector2d&, const geom::Triangulation&) { return false; };
  plant.set_ptu(geom::point_beam_at(rig, *plant.seen_at({320, 240}))->ptu);
  const auto exact = point_model(plant, calib, *clock, req);
  EXPECT_TRUE(exact.converged);
  EXPECT_FALSE(exact.accepted);
  EXPECT_GT(exact.iterations, taken.iterations);
}

// A coarse PTU (twice the D46's step: one count moves the spot ~2.7 px at 30 m, so the best pair
// is within 1.9 px of any destination) cannot put every spot within 1 px: pointing ends on its
// best count pair when that is within the tolerance plus half a pixel and says so, and its
// reported error is what the truth shows.
TEST(ModelPointing, EndsOnTheBestReachableCountPairOfACoarsePtu) {
  const auto rig = test::nominal_rig();
  auto clock = std::make_shared<FastClock>();
  const CameraPose cam = test_camera();
  SyntheticPlant plant(clock, rig, cam, {{30.0, -3.0, 3.0, -6.0, 6.0}}, 4);
  plant.resolution_rad *= 2.0;
  geom::RigCalibration calib;
  calib.extrinsics = rig;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> ux(40, 600), uy(40, 440);
  int exact = 0, best_pair = 0, failed = 0;
  for (int i = 0; i < 30; ++i) {
    plant.set_ptu(geom::point_beam_at(rig, *plant.seen_at({ux(rng), uy(rng)}))->ptu);
    PointingRequest req;
    req.camera = cam;
    req.destination_px = {ux(rng), uy(rng)};
    req.range_guess_m = 20;
    req.near_m = 5;
    req.far_m = 100;
    const auto out = point_model(plant, calib, *clock, req);
    const auto truth = plant.true_spot_px(plant.ptu());
    ASSERT_TRUE(truth.has_value()) << "case " << i;
    const double truth_err = (*truth - req.destination_px).norm();
    if (!out.converged) {
      ++failed;
      std::cout << "case " << i << ": " << out.note << ", error " << out.final_error_px << "\n";
      continue;
    }
    EXPECT_LE(out.final_error_px, 1.5) << "case " << i << " " << out.note;
    EXPECT_NEAR(out.final_error_px, truth_err, 0.5) << "case " << i << ": reported vs truth";
    if (out.note == "converged")
      ++exact;
    else
      ++best_pair;
  }
  std::cout << exact << " within 1 px, " << best_pair << " on their best count pair, " << failed
            << " not converged\n";
  EXPECT_GE(exact + best_pair, 28) << "of 30";
  EXPECT_GT(best_pair, 0) << "a coarse PTU must leave some destinations outside 1 px";
}

TEST(PaperPointing, ConvergesSlowlyOnASmoothSurface) {
  const auto rig = test::nominal_rig();
  auto clock = std::make_shared<FastClock>();
  const CameraPose cam = test_camera();
  SyntheticPlant plant(clock, rig, cam, {{30.0, -3.0, 3.0, -6.0, 6.0}}, 2);
  geom::RigCalibration calib;
  calib.extrinsics = rig;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(40, 600), uy(40, 440);
  for (int i = 0; i < 5; ++i) {
    const auto p0 = plant.seen_at({ux(rng), uy(rng)});
    ASSERT_TRUE(p0.has_value());
    plant.set_ptu(geom::point_beam_at(rig, *p0)->ptu);
    PointingRequest req;
    req.camera = cam;
    req.destination_px = {ux(rng), uy(rng)};
    const auto paper = point_paper(plant, calib, *clock, req);
    EXPECT_TRUE(paper.converged) << paper.status.to_string() << " after " << paper.iterations;
    EXPECT_LE(paper.final_error_px, 2.0);
    EXPECT_GT(paper.iterations, 10) << "1/m per step cannot be quick";
  }
}

// A faint far spot (f / range = 20) whose detected centroid is off by a fixed 0.6 px per count
// pair (speckle): a single pair's look can read within the 1 px tolerance while the beam is
// 1.6 px off. Model pointing checks a neighbouring pair and averages (15 of 20 here): every
// converged run ends within 1.3 px in truth (measured: 1.24 px at worst).
TEST(ModelPointing, AveragesTheSpeckleBiasOfAFaintFarSpot) {
  auto clock = std::make_shared<FastClock>();
  const CameraPose cam = test_camera();
  const geom::RigExtrinsics rig = test::nominal_rig();
  SyntheticPlant plant(clock, rig, cam, {{150.0, -40.0, 40.0, -30.0, 30.0}}, 3);
  plant.noise_px = 0.05;
  plant.pair_bias_px = 0.6;
  geom::RigCalibration calib;
  calib.extrinsics = rig;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(40, 600), uy(40, 440);
  int converged = 0, checked = 0;
  double worst = 0;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector2d dest(ux(rng), uy(rng));
    PointingRequest req;
    req.camera = cam;
    req.destination_px = dest;
    req.range_guess_m = 150.0;
    req.near_m = 5;
    req.far_m = 200;
    const auto out = point_model(plant, calib, *clock, req);
    if (!out.converged) continue;
    ++converged;
    checked += out.note.find("speckle-averaged") != std::string::npos;
    const auto truth = plant.true_spot_px(plant.ptu());
    ASSERT_TRUE(truth.has_value());
    worst = std::max(worst, (*truth - dest).norm());
  }
  std::cout << "converged " << converged << " of 20, speckle-averaged " << checked
            << ", worst truth error " << worst << " px\n";
  EXPECT_GE(converged, 19);
  EXPECT_GE(checked, 1);
  EXPECT_LE(worst, 1.3);
}

// A board at 20 m in front of a far wall, and below the camera's view at 8 m a low wall that
// blocks the beam (which leaves the mirror a metre below the camera) whenever it is aimed past
// 27 m at the board's pixel; aimed short of 17 m it passes over the board to the far wall. The
// first aim, at the last spot's 14 m, lands on the far wall and sends the fronto-parallel guess
// to 100 m, where the beam is blocked: pointing must then search between the aims it saw a
// spot at and those it lost it at, not go on looking past the lost aim.
TEST(ModelPointing, FindsABoardWhoseFartherAimsAreBlockedOutOfView) {
  const auto rig = test::nominal_rig();
  auto clock = std::make_shared<FastClock>();
  const CameraPose cam = test_camera();
  SyntheticPlant plant(clock, rig, cam,
                       {{100.0, -40.0, 40.0, -20.0, 20.0},  // far wall
                        {20.0, -0.3, 0.3, 0.95, 1.35},      // the board
                        {8.0, -3.0, 3.0, -1.0, 0.45}},      // the low wall, out of view
                       6);
  geom::RigCalibration calib;
  calib.extrinsics = rig;
  const Eigen::Vector2d dest(320, 240);
  const auto pd = plant.seen_at(dest);
  ASSERT_TRUE(pd.has_value());
  ASSERT_NEAR(pd->x(), 20.0, 1e-6) << "the destination is on the board";
  const auto low_wall_pixel = plant.seen_at({320, 470});
  ASSERT_TRUE(low_wall_pixel.has_value());
  ASSERT_GT(low_wall_pixel->x(), 50.0) << "the low wall is out of the camera's view";
  plant.set_ptu(geom::point_beam_at(rig, *plant.seen_at({400, 100}))->ptu);
  PointingRequest req;
  req.camera = cam;
  req.destination_px = dest;
  req.range_guess_m = 14;
  req.near_m = 2;
  req.far_m = 150;
  const auto out = point_model(plant, calib, *clock, req);
  std::cout << out.note << " after " << out.iterations << " iterations\n";
  for (const auto& h : out.history)
    std::cout << "  aimed at " << h.aim_range_m
              << " m: " << (h.spot_px ? std::to_string(h.error_px) + " px" : std::string("no spot"))
              << "\n";
  ASSERT_TRUE(out.converged) << out.status.to_string() << " (" << out.note << ")";
  const auto truth = plant.true_spot_px(plant.ptu());
  ASSERT_TRUE(truth.has_value());
  EXPECT_LE((*truth - dest).norm(), 1.5);
  // Half way back from the blocked aim lands on the board at once; without that (aiming on from
  // the far wall's spot) it took 9 moves, creeping up the board from 17 m.
  EXPECT_LE(out.iterations, 6);
}

}  // namespace
}  // namespace ldv::control
