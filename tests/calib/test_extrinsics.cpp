// The extrinsic solvers on synthetic observations from a known rig: the paper's four-step
// baseline, the joint Ceres solve, covariance and the gradient checks of every cost function.
#include <gtest/gtest.h>

#include <random>

#include "ldv/calib/extrinsics.h"
#include "ldv/calib/synthetic.h"
#include "ldv/geometry/triangulation.h"

namespace ldv::calib {
namespace {

struct Data {
  synthetic::Setup setup;
  std::vector<SpotObservation> obs;
};

Data make_data(std::uint32_t seed, bool noise) {
  Data d{synthetic::make_setup(seed), {}};
  if (!noise) {
    d.setup.spot_noise_px = 0.0;
    d.setup.corner_noise_px = 0.0;
    d.setup.ptu_pointing_error = false;
    d.setup.prior.lens_to_mirror_m = lens_to_mirror_at_home_m(d.setup.truth);
  }
  std::mt19937 rng(seed + 100);
  d.obs = synthetic::spot_observations(d.setup, rng);
  return d;
}

TEST(Extrinsics, SyntheticDataHasEnoughSpots) {
  const Data d = make_data(1, true);
  EXPECT_GT(d.obs.size(), 250u) << "spots " << d.obs.size();
  // The true rig explains the observations to the noise level.
  const ResidualStats s = residual_stats(d.setup.truth, d.obs);
  EXPECT_LT(s.rms_px, 1.0) << "rms " << s.rms_px;
}

TEST(Extrinsics, NoiseFreeJointSolveRecoversTheTruth) {
  const Data d = make_data(2, false);
  const BaselineResult base = four_step_baseline(d.obs, d.setup.prior);
  ASSERT_TRUE(base.ok()) << base.error;
  const JointResult j = solve_joint(d.obs, d.setup.prior, base.rig);
  ASSERT_TRUE(j.ok()) << j.error;
  const ExtrinsicsErrors e = compare_extrinsics(j.rig, d.setup.truth, d.setup.design);
  // Corners are exact, so solvePnP's board planes are exact up to its convergence.
  EXPECT_LT(e.max_rotation_mrad(), 0.01) << "rot " << e.max_rotation_mrad();
  EXPECT_LT(e.max_translation_mm(), 0.05) << "trans " << e.max_translation_mm();
  EXPECT_LT(j.residuals.rms_px, 1e-3) << "rms " << j.residuals.rms_px;
}

TEST(Extrinsics, JointBeatsTheFourStepBaselineOnTheLaserRay) {
  const Data d = make_data(3, true);
  const BaselineResult base = four_step_baseline(d.obs, d.setup.prior);
  ASSERT_TRUE(base.ok()) << base.error;
  const JointResult j = solve_joint(d.obs, d.setup.prior, base.rig);
  ASSERT_TRUE(j.ok()) << j.error;
  const ExtrinsicsErrors eb = compare_extrinsics(base.rig, d.setup.truth, d.setup.design);
  const ExtrinsicsErrors ej = compare_extrinsics(j.rig, d.setup.truth, d.setup.design);
  EXPECT_LT(j.residuals.rms_px, base.residuals.rms_px)
      << "joint " << j.residuals.rms_px << " baseline " << base.residuals.rms_px;
  // The laser ray as the camera sees it is what triangulation needs.
  EXPECT_LT(ej.home_beam_in_camera_mrad, 0.05) << ej.home_beam_in_camera_mrad;
  EXPECT_LT(ej.home_virtual_source_in_camera_mm, 3.0) << ej.home_virtual_source_in_camera_mm;
  EXPECT_LT(ej.home_beam_in_camera_mrad, 0.5 * eb.home_beam_in_camera_mrad)
      << "joint " << ej.home_beam_in_camera_mrad << " baseline " << eb.home_beam_in_camera_mrad;
}

TEST(Extrinsics, CovarianceIsConsistentWithTheActualErrors) {
  // Over several seeds, the normalised error of the camera rotation and the mirror offset stays
  // within a few sigma (the covariance is neither wildly optimistic nor empty).
  for (std::uint32_t seed : {11u, 12u, 13u}) {
    const Data d = make_data(seed, true);
    const BaselineResult base = four_step_baseline(d.obs, d.setup.prior);
    ASSERT_TRUE(base.ok()) << base.error;
    const JointResult j = solve_joint(d.obs, d.setup.prior, base.rig);
    ASSERT_TRUE(j.ok()) << j.error;
    ASSERT_TRUE(j.uncertainty.valid) << j.uncertainty.error;
    const ExtrinsicsErrors e = compare_extrinsics(j.rig, d.setup.truth, d.setup.design);
    const double sig_rc = 1e3 * j.uncertainty.camera_r0_rad.norm();
    EXPECT_GT(sig_rc, 0.0);
    EXPECT_LT(e.camera_r0_mrad, 5.0 * sig_rc)
        << "seed " << seed << " err " << e.camera_r0_mrad << " mrad, sigma " << sig_rc;
    const double sig_tc = 1e3 * j.uncertainty.camera_t_m.norm();
    EXPECT_LT(e.camera_t_mm, 5.0 * sig_tc)
        << "seed " << seed << " err " << e.camera_t_mm << " mm, sigma " << sig_tc;
    EXPECT_GT(j.uncertainty.lens_to_mirror_m, 0.0);
  }
}

TEST(Extrinsics, GaugeIsHeld) {
  const Data d = make_data(4, true);
  const BaselineResult base = four_step_baseline(d.obs, d.setup.prior);
  const JointResult j = solve_joint(d.obs, d.setup.prior, base.rig);
  ASSERT_TRUE(j.ok()) << j.error;
  EXPECT_NEAR(ptu_roll_about_beam_rad(j.rig, d.setup.design), 0.0, 1e-6);
  EXPECT_NEAR(lens_to_mirror_at_home_m(j.rig), d.setup.prior.lens_to_mirror_m, 0.002);
}

TEST(Extrinsics, EveryCostFunctionPassesTheGradientChecker) {
  const Data d = make_data(5, true);
  // Probe away from the truth too, where the Jacobian has no special structure.
  geom::RigExtrinsics at = d.setup.truth;
  at.mirror_offset_in_ptu_m += 0.003;
  at.camera_t_in_ldv_m.x() += 0.01;
  for (const geom::RigExtrinsics& rig : {d.setup.truth, at}) {
    const auto entries = check_cost_gradients(d.obs, d.setup.prior, rig, 12, 1e-6);
    ASSERT_EQ(entries.size(), 14u);
    std::set<std::string> names;
    for (const auto& e : entries) {
      names.insert(e.cost);
      EXPECT_TRUE(e.ok) << e.cost << " max relative error " << e.max_relative_error << "\n"
                        << e.log;
    }
    EXPECT_EQ(names.size(), 3u);
  }
}

// The bundle adjustment (board poses as parameters beside the rig, corner reprojections as
// residuals): its two cost functions through the gradient checker, at solvePnP's poses.
TEST(Extrinsics, BundleAdjustmentCostsPassTheGradientChecker) {
  synthetic::Setup s = synthetic::make_setup(9);
  std::mt19937 rng(109);
  std::vector<BoardObservation> boards;
  const auto obs = synthetic::spot_observations(s, rng, {3, 8}, 4, &boards);
  ASSERT_GE(boards.size(), 2u);
  geom::RigExtrinsics at = s.truth;
  at.camera_t_in_ldv_m.y() -= 0.01;
  const std::vector<BoardObservation> two(boards.begin(), boards.begin() + 2);
  const auto entries = check_cost_gradients(obs, s.prior, at, 4, 1e-6, two);
  int on_board = 0, corner = 0;
  for (const auto& e : entries) {
    on_board += e.cost == "spot_on_board";
    corner += e.cost == "board_corner";
    EXPECT_TRUE(e.ok) << e.cost << " max relative error " << e.max_relative_error << "\n" << e.log;
  }
  EXPECT_EQ(on_board, 8) << "spot_on_board probes";
  EXPECT_EQ(corner, 8) << "board_corner probes";
}

// With noisy corners, solvePnP's board depths are off; the bundle adjustment estimates them
// from the corners and the spots together: the laser ray stays within the frozen solve's error
// and the covariance (now over the board poses too) stays valid.
TEST(Extrinsics, BundleAdjustmentRefinesTheBoardsAndKeepsTheRay) {
  synthetic::Setup s = synthetic::make_setup(10);
  s.corner_noise_px = 0.3;
  std::mt19937 rng(110);
  std::vector<BoardObservation> boards;
  const auto obs = synthetic::spot_observations(s, rng, {3, 5, 8}, 5, &boards);
  const BaselineResult base = four_step_baseline(obs, s.prior);
  ASSERT_TRUE(base.ok()) << base.error;
  const JointResult ba = solve_joint(obs, s.prior, base.rig, {}, boards);
  ASSERT_TRUE(ba.ok()) << ba.error;
  ASSERT_EQ(ba.boards.size(), boards.size());
  ASSERT_TRUE(ba.uncertainty.valid) << ba.uncertainty.error;
  JointOptions frozen;
  frozen.refine_boards = false;
  const JointResult jf = solve_joint(obs, s.prior, base.rig, frozen);
  ASSERT_TRUE(jf.ok()) << jf.error;
  const ExtrinsicsErrors eb = compare_extrinsics(ba.rig, s.truth, s.design);
  const ExtrinsicsErrors ef = compare_extrinsics(jf.rig, s.truth, s.design);
  EXPECT_LT(eb.home_beam_in_camera_mrad, 0.1) << "BA " << eb.home_beam_in_camera_mrad;
  EXPECT_LT(eb.home_virtual_source_in_camera_mm, 5.0) << eb.home_virtual_source_in_camera_mm;
  EXPECT_LT(ba.residuals.rms_px, 1.0) << "BA spot rms " << ba.residuals.rms_px;
  // The generator's intrinsics are exact, so the focal scales can only cost a little here; with
  // them held, the refined boards must not lose to the frozen planes.
  JointOptions held;
  held.refine_focal = false;
  const JointResult bh = solve_joint(obs, s.prior, base.rig, held, boards);
  ASSERT_TRUE(bh.ok()) << bh.error;
  const ExtrinsicsErrors eh = compare_extrinsics(bh.rig, s.truth, s.design);
  EXPECT_LE(eh.home_beam_in_camera_mrad, 1.5 * ef.home_beam_in_camera_mrad + 0.01)
      << "BA " << eh.home_beam_in_camera_mrad << " frozen " << ef.home_beam_in_camera_mrad;
  for (const auto& [zoom, scale] : ba.focal_scales)
    EXPECT_NEAR(scale, 1.0, 0.005) << "zoom " << zoom;
}

TEST(Extrinsics, BaselineNeedsSevenSpots) {
  Data d = make_data(6, true);
  d.obs.resize(6);
  const BaselineResult base = four_step_baseline(d.obs, d.setup.prior);
  EXPECT_FALSE(base.ok());
  EXPECT_NE(base.error.find("7"), std::string::npos) << base.error;
}

TEST(Extrinsics, RobustLossSurvivesOutliers) {
  Data d = make_data(7, true);
  std::mt19937 rng(70);
  std::uniform_real_distribution<double> off(20.0, 60.0);
  for (size_t i = 0; i < d.obs.size(); i += 15) d.obs[i].spot_px.x() += off(rng);  // wrong blobs
  const BaselineResult base = four_step_baseline(d.obs, d.setup.prior);
  ASSERT_TRUE(base.ok()) << base.error;
  const JointResult j = solve_joint(d.obs, d.setup.prior, base.rig);
  ASSERT_TRUE(j.ok()) << j.error;
  const ExtrinsicsErrors e = compare_extrinsics(j.rig, d.setup.truth, d.setup.design);
  EXPECT_LT(e.home_beam_in_camera_mrad, 0.1) << e.home_beam_in_camera_mrad;
}

TEST(Extrinsics, TriangulationWithTheJointRigIsAccurateAt30m) {
  const Data d = make_data(8, true);
  const BaselineResult base = four_step_baseline(d.obs, d.setup.prior);
  const JointResult j = solve_joint(d.obs, d.setup.prior, base.rig);
  ASSERT_TRUE(j.ok()) << j.error;
  std::mt19937 rng(80);
  double s2 = 0;
  int n = 0;
  const int zoom = d.setup.zoom_max;
  for (int i = 0; i < 40; ++i) {
    const auto m =
        synthetic::measure(d.setup, rng, synthetic::random_target(d.setup, rng, 30.0, 0.1), zoom);
    ASSERT_TRUE(m);
    const auto t =
        geom::triangulate_spot(j.rig, d.setup.intrinsics.at(zoom), m->cam_pan_rad, m->cam_tilt_rad,
                               m->ptu_pan_rad, m->ptu_tilt_rad, m->spot_px);
    ASSERT_TRUE(t);
    s2 += std::pow(t->distance_m - m->truth_distance_m, 2);
    ++n;
  }
  const double rms = std::sqrt(s2 / n);
  // eq. 9 with 0.3 px at f = 27450 and 0.012857 deg over B ~ 1 m: about 0.21 m.
  EXPECT_LT(rms, 0.21) << "rms depth error at 30 m " << rms;
}

}  // namespace
}  // namespace ldv::calib
