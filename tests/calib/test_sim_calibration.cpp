// The whole calibration procedure on the simulated lab (rendered board views, laser spots found
// in laser on/off frames, the simulated LDV's autofocus), with a small number of poses so that it
// stays fast. The simulator's truth is used here only to check the results.
#include <gtest/gtest.h>

#if __has_include("ldv/sim/world.h")
#include <cstdio>
#include <filesystem>

#include "ldv/calib/calibration_file.h"
#include "ldv/calib/procedure.h"
#include "ldv/calib/sim_operator.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/world.h"

namespace ldv::calib {
namespace {

struct SimRun {
  std::shared_ptr<sim::World> world;
  ProcedureResult result;
  ExtrinsicsPrior prior;
};

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

const SimRun& lab_run() {
  static const SimRun run = [] {
    SimRun r;
    const std::uint64_t seed = 3;
    r.world = std::make_shared<sim::World>(sim::load_scene(sim::scene_path("lab")), seed);
    auto clock = std::make_shared<FastClock>();
    DeviceSet devices = sim::make_sim_devices(r.world, clock, seed);
    sim_harness::SimOperator op(r.world);
    op.focus_target_ids = {21, 27, 33, 36};  // 10, 30, 60, 80 m
    op.plane_grid = 4;
    ProcedureOptions o;
    o.wizard = sim_harness::lab_wizard_config(*r.world, seed);
    o.wizard.zooms = {0, 4096, 10240};
    o.wizard.min_focus_samples = 4;
    o.wizard.min_plane_points = 12;
    o.views_per_zoom = 3;
    o.boards = 3;
    o.spots_per_side = 4;
    o.focus_targets = 4;
    r.prior = o.wizard.prior;
    r.result = run_calibration(devices, op, o);
    return r;
  }();
  return run;
}

TEST(SimCalibration, RunsEveryStepOnTheLab) {
  const SimRun& r = lab_run();
  ASSERT_TRUE(r.result.status.ok()) << r.result.status.to_string() << "\n" << joined(r.result.log);
  EXPECT_EQ(r.result.wizard.step(), WizardStep::save);
  EXPECT_GT(r.result.device_time_s, 0.0);
}

TEST(SimCalibration, IntrinsicsMatchTheSimulatedCamera) {
  const SimRun& r = lab_run();
  ASSERT_TRUE(r.result.status.ok()) << r.result.status.to_string();
  for (const auto& e : r.result.wizard.calibration().intrinsics.entries()) {
    const geom::Intrinsics t = r.world->intrinsics_at_zoom(e.zoom_position);
    const double rel = std::abs(e.intrinsics.fx_px / t.fx_px - 1.0);
    EXPECT_LT(rel, 0.02) << "zoom " << e.zoom_position << " fx " << e.intrinsics.fx_px << " truth "
                         << t.fx_px;
    EXPECT_LT(e.reprojection_rms_px, 0.5) << "zoom " << e.zoom_position;
  }
}

TEST(SimCalibration, JointExtrinsicsRecoverTheRigAndBeatTheBaseline) {
  const SimRun& r = lab_run();
  ASSERT_TRUE(r.result.status.ok()) << r.result.status.to_string();
  const auto& j = r.result.wizard.joint();
  const auto& b = r.result.wizard.baseline();
  ASSERT_TRUE(j && j->ok());
  ASSERT_TRUE(b && b->ok());
  EXPECT_GE(r.result.wizard.spots().size(), 30u) << joined(r.result.log);
  const auto truth = r.world->rig_extrinsics();
  const ExtrinsicsErrors ej = compare_extrinsics(j->rig, truth, r.prior.design);
  const ExtrinsicsErrors eb = compare_extrinsics(b->rig, truth, r.prior.design);
  // The laser ray in the camera frame is what triangulation uses.
  EXPECT_LT(ej.home_beam_in_camera_mrad, 0.5)
      << "joint " << ej.home_beam_in_camera_mrad << " baseline " << eb.home_beam_in_camera_mrad;
  EXPECT_LT(ej.home_virtual_source_in_camera_mm, 10.0) << ej.home_virtual_source_in_camera_mm;
  EXPECT_LT(ej.home_beam_in_camera_mrad, eb.home_beam_in_camera_mrad);
  EXPECT_LT(j->residuals.rms_px, b->residuals.rms_px)
      << "joint " << j->residuals.rms_px << " baseline " << b->residuals.rms_px;
  EXPECT_LT(j->residuals.rms_px, 1.0) << j->residuals.rms_px;
}

TEST(SimCalibration, FocusCurveAndPlaneFit) {
  const SimRun& r = lab_run();
  ASSERT_TRUE(r.result.status.ok()) << r.result.status.to_string();
  const auto& f = r.result.wizard.focus();
  ASSERT_TRUE(f && f->ok());
  EXPECT_GE(r.result.focus_samples.size(), 4u);
  EXPECT_LT(f->max_abs_steps, 40.0) << f->max_abs_steps;
  // Triangulated distances of the focus targets against the truth.
  for (const PointedSpot& p : r.result.focus_points) {
    const double truth =
        r.world->trace_beam(p.spot.ptu_pan_rad, p.spot.ptu_tilt_rad, 0.0).distance_m;
    EXPECT_NEAR(p.triangulation.distance_m, truth, 0.01 * truth + 0.05)
        << "target at " << truth << " m";
  }
  const auto& plane = r.result.wizard.plane();
  ASSERT_TRUE(plane && plane->ok);
  EXPECT_LT(1e3 * plane->mean_abs_error_m, 15.0) << 1e3 * plane->mean_abs_error_m << " mm";
}

TEST(SimCalibration, SavedFileLoadsBack) {
  const SimRun& r = lab_run();
  ASSERT_TRUE(r.result.status.ok()) << r.result.status.to_string();
  CalibrationWizard w = r.result.wizard;
  const std::string path =
      (std::filesystem::temp_directory_path() / "ldv_sim_calibration_test.yaml").string();
  ASSERT_TRUE(w.save(path).ok()) << w.status().last_error;
  const auto loaded = load_calibration(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().to_string();
  EXPECT_LT(
      (loaded->extrinsics.camera_t_in_ldv_m - w.calibration().extrinsics.camera_t_in_ldv_m).norm(),
      1e-9);
  EXPECT_EQ(loaded->intrinsics.entries().size(), w.calibration().intrinsics.entries().size());
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace ldv::calib
#endif
