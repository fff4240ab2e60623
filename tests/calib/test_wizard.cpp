// The wizard state machine end to end on synthetic data: intrinsics from projected boards at six
// zooms, extrinsics from synthetic spots, the focus curve, the plane check, the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "ldv/calib/synthetic.h"
#include "ldv/calib/wizard.h"
#include "ldv/geometry/triangulation.h"

namespace ldv::calib {
namespace {

std::vector<cv::Point2f> project_board(const BoardSpec& b, const geom::Intrinsics& k,
                                       const geom::Rigid3& cam_from_board, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 0.1);
  std::vector<cv::Point2f> out;
  for (const cv::Point3f& p : b.object_points()) {
    const auto px = geom::project(k, cam_from_board * Eigen::Vector3d(p.x, p.y, p.z));
    if (!px || !geom::in_image(k, *px, 1.0)) return {};
    out.emplace_back(static_cast<float>(px->x() + n(rng)), static_cast<float>(px->y() + n(rng)));
  }
  return out;
}

TEST(Wizard, RunsEveryStepOnSyntheticData) {
  const synthetic::Setup s = synthetic::make_setup(21);
  WizardConfig cfg;
  cfg.board = s.board;
  cfg.zooms = {0, 1024, 2048, 3072, 4096, 5120};
  cfg.prior = s.prior;
  cfg.ptu_resolution_rad = s.ptu_resolution_rad;
  CalibrationWizard w(cfg);
  EXPECT_EQ(w.status().step_name, "intrinsics");
  EXPECT_NE(w.status().instruction.find("Zoom 0"), std::string::npos) << w.status().instruction;
  EXPECT_FALSE(w.next().ok());  // no views yet
  EXPECT_FALSE(w.status().last_error.empty());

  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ang(-0.5, 0.5);
  const double span = s.board.square_m * (s.board.inner_cols - 1);
  for (int z : cfg.zooms) {
    const geom::Intrinsics k = s.intrinsics.at(z);
    const double dist = k.fx_px * span / 320.0;
    int added = 0;
    for (int tries = 0; added < cfg.min_views_per_zoom + 2 && tries < 100; ++tries) {
      geom::Rigid3 pose;
      pose.rotation = geom::rot_pan(ang(rng)) * geom::rot_tilt(ang(rng));
      pose.translation = Eigen::Vector3d(-0.5 * span, -0.3 * span, dist) +
                         0.1 * dist * Eigen::Vector3d(ang(rng), ang(rng), 0);
      const auto corners = project_board(s.board, k, pose, rng);
      if (corners.empty()) continue;
      ASSERT_TRUE(w.add_board_view(z, corners).ok());
      ++added;
    }
  }
  EXPECT_DOUBLE_EQ(w.status().progress, 1.0);
  ASSERT_TRUE(w.next().ok()) << w.status().last_error;
  ASSERT_EQ(w.status().residuals.size(), cfg.zooms.size());
  for (int z : cfg.zooms) {
    const double f = w.calibration().intrinsics.at(z).fx_px, ft = s.intrinsics.at(z).fx_px;
    EXPECT_NEAR(f, ft, 0.02 * ft) << "zoom " << z;
  }
  // One principal point for every zoom (WizardConfig::shared_principal_point), near the truth.
  const geom::Intrinsics wide = w.calibration().intrinsics.at(0);
  for (int z : cfg.zooms) {
    EXPECT_DOUBLE_EQ(w.calibration().intrinsics.at(z).cx_px, wide.cx_px) << "zoom " << z;
    EXPECT_DOUBLE_EQ(w.calibration().intrinsics.at(z).cy_px, wide.cy_px) << "zoom " << z;
  }
  EXPECT_NEAR(wide.cx_px, s.intrinsics.at(0).cx_px, 3.0);
  EXPECT_NEAR(wide.cy_px, s.intrinsics.at(0).cy_px, 3.0);

  // Extrinsics.
  EXPECT_EQ(w.status().step_name, "extrinsics");
  EXPECT_FALSE(w.add_focus_sample(10, 2581).ok());  // wrong step, clear error
  EXPECT_NE(w.status().last_error.find("extrinsics"), std::string::npos);
  std::mt19937 rng2(6);
  for (const SpotObservation& o : synthetic::spot_observations(s, rng2, {3, 5})) {
    ASSERT_TRUE(w.add_spot_observation(o).ok()) << w.status().last_error;
  }
  w.pick(320, 240);
  EXPECT_TRUE(w.take_seed().has_value());
  EXPECT_FALSE(w.take_seed().has_value());
  ASSERT_TRUE(w.next().ok()) << w.status().last_error;
  ASSERT_TRUE(w.joint().has_value());
  EXPECT_LT(w.joint()->residuals.rms_px, 1.0);
  const auto e = compare_extrinsics(w.calibration().extrinsics, s.truth, s.design);
  EXPECT_LT(e.home_beam_in_camera_mrad, 0.1) << e.home_beam_in_camera_mrad;

  // Focus curve.
  EXPECT_EQ(w.status().step_name, "focus curve");
  const geom::FocusLaw truth_focus;
  for (double d : {5.0, 10.0, 20.0, 40.0, 80.0, 140.0})
    ASSERT_TRUE(w.add_focus_sample(d, std::round(truth_focus.step_for_distance(d))).ok());
  ASSERT_TRUE(w.next().ok()) << w.status().last_error;
  EXPECT_NEAR(w.calibration().focus.step_for_distance(30.0), truth_focus.step_for_distance(30.0),
              2.0);

  // Validation: a plane 6.2 m out, triangulated with the wizard's calibration.
  EXPECT_EQ(w.status().step_name, "validation");
  const auto home = geom::laser_ray(s.truth, 0.0, 0.0);
  const Eigen::Vector3d centre = home->virtual_source_in_ldv + 6.2 * home->direction_in_ldv;
  const synthetic::Plane plane{-home->direction_in_ldv, -home->direction_in_ldv.dot(centre)};
  const Eigen::Vector3d u = home->direction_in_ldv.unitOrthogonal();
  const Eigen::Vector3d v = home->direction_in_ldv.cross(u);
  const int zoom = 5120;
  for (int a = 0; a < 6; ++a) {
    for (int c = 0; c < 6; ++c) {
      const auto m = synthetic::measure(s, rng2, centre + (a - 2.5) * 0.1 * u + (c - 2.5) * 0.1 * v,
                                        zoom, plane);
      ASSERT_TRUE(m);
      const auto t = geom::triangulate_spot(
          w.calibration().extrinsics, w.calibration().intrinsics.at(zoom), m->cam_pan_rad,
          m->cam_tilt_rad, m->ptu_pan_rad, m->ptu_tilt_rad, m->spot_px);
      ASSERT_TRUE(t);
      ASSERT_TRUE(w.add_plane_point(t->point_in_ldv).ok());
    }
  }
  ASSERT_TRUE(w.next().ok()) << w.status().last_error;
  ASSERT_TRUE(w.plane().has_value());
  EXPECT_LT(w.plane()->mean_abs_error_m, 0.03) << w.plane()->mean_abs_error_m;

  // Save.
  EXPECT_EQ(w.status().step_name, "save");
  const std::string path =
      (std::filesystem::temp_directory_path() / "ldv_calib_wizard.yaml").string();
  ASSERT_TRUE(w.save(path).ok()) << w.status().last_error;
  EXPECT_EQ(w.status().step_name, "done");
  const auto back = load_calibration(path);
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  EXPECT_EQ(back->intrinsics.entries().size(), cfg.zooms.size());
  EXPECT_NEAR(back->focus.a, w.calibration().focus.a, 1e-15);
}

TEST(Wizard, BackAndSaveRulesGiveErrors) {
  WizardConfig cfg;
  cfg.zooms = {0};
  CalibrationWizard w(cfg);
  EXPECT_FALSE(w.back().ok());
  EXPECT_FALSE(w.save("/tmp/never.yaml").ok());
  EXPECT_NE(w.status().last_error.find("intrinsics"), std::string::npos);
  EXPECT_FALSE(w.add_board_view(7, {}).ok());
  EXPECT_NE(w.status().last_error.find("zoom 7"), std::string::npos) << w.status().last_error;
}

}  // namespace
}  // namespace ldv::calib
