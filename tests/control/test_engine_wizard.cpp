// The calibration wizard on the engine (issues #6 and #8): the Engine driven through Wizard and
// WizardPick commands on the simulated lab (fast clock), the simulator placing the board through
// the operator assist, every step through to Save and Load; and the errors an operator can cause
// (Accept without a board, a click outside the image, Save to a bad path, Load of a malformed
// file), which must end in last_error and never in a crash. The configuration is reduced (three
// zooms, three views each, 4x4 spots on three boards (after a cancelled one), four targets, a 3x3
// plane grid) so that the test stays short. The simulator's truth is read here only to check the
// results.
#if __has_include("ldv/sim/sim_devices.h") && __has_include("ldv/calib/sim_operator.h")
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "ldv/calib/calibration_file.h"
#include "ldv/calib/sim_operator.h"
#include "ldv/control/engine.h"
#include "ldv/control/engine_wizard.h"
#include "ldv/sim/scene.h"
#include "ldv/sim/sim_devices.h"
#include "ldv/sim/truth.h"
#include "ldv/sim/world.h"

namespace ldv::control {
namespace {

constexpr std::uint64_t kSeed = 5;

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("ldv_engine_wizard_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

struct Lab {
  std::shared_ptr<sim::World> world;
  DeviceSet devices;
  geom::RigCalibration start_calibration;
  std::unique_ptr<Engine> engine;

  explicit Lab(bool with_assist) {
    devices =
        sim::make_sim_devices_from_scene(sim::scene_path("lab"), make_clock(true), kSeed, &world);
    start_calibration = sim::dev_calibration_from_scene(*world);
    start_calibration.source = "scene (test)";
    auto setup = std::make_shared<WizardSetup>();
    setup->procedure.wizard = calib::sim_harness::lab_wizard_config(*world, kSeed);
    calib::WizardConfig& c = setup->procedure.wizard;
    c.zooms = {0, 4096, 10240};
    c.min_views_per_zoom = 3;
    c.min_boards = 3;
    c.min_spots = 30;
    c.min_focus_samples = 4;
    c.min_plane_points = 8;
    setup->procedure.views_per_zoom = 3;
    setup->procedure.boards = 5;
    setup->procedure.spots_per_side = 4;
    setup->procedure.focus_targets = 4;
    if (with_assist) {
      auto op = std::make_shared<calib::sim_harness::SimOperator>(world);
      op->focus_target_ids = {21, 27, 33, 36};  // 10, 30, 60, 80 m
      op->plane_grid = 3;
      setup->assist = op;
    }
    EngineOptions o;
    o.wizard = setup;
    engine = std::make_unique<Engine>(devices, start_calibration, o);
  }

  const WizardView& run(WizardAction a, const std::string& path = {}, std::stop_token stop = {}) {
    engine->execute(Wizard{a, path}, stop);
    return view();
  }
  const WizardView& click(double x, double y) {
    engine->execute(WizardPick{x, y});
    return view();
  }
  const WizardView& view() {
    engine->publish(false);
    last = engine->snapshot();
    return last->wizard;
  }
  SnapshotPtr last;
};

std::string describe(const WizardView& v) {
  return "step '" + v.step + "', progress " + std::to_string(v.progress) + ", instruction '" +
         v.instruction + "', last_error '" + v.last_error + "'";
}

TEST(EngineWizard, OperatorErrorsEndInLastErrorNotACrash) {
  Lab lab(false);  // nobody places the board
  EXPECT_FALSE(lab.view().active);
  const WizardView& before = lab.run(WizardAction::accept);
  EXPECT_FALSE(before.active);
  EXPECT_NE(before.last_error.find("not running"), std::string::npos) << describe(before);

  const WizardView& started = lab.run(WizardAction::start);
  ASSERT_TRUE(started.active) << describe(started);
  EXPECT_EQ(started.step, "intrinsics");
  EXPECT_TRUE(started.last_error.empty()) << describe(started);
  EXPECT_DOUBLE_EQ(started.progress, 0.0);

  // No board in the lab: Accept says so and adds nothing.
  lab.world->remove_board();
  const WizardView& no_board = lab.run(WizardAction::accept);
  EXPECT_EQ(no_board.step, "intrinsics");
  EXPECT_NE(no_board.last_error.find("no checkerboard"), std::string::npos) << describe(no_board);
  EXPECT_DOUBLE_EQ(no_board.progress, 0.0);

  // A click outside the image (and one that is no number at all).
  const WizardView& outside = lab.click(-3.0, 5000.0);
  EXPECT_NE(outside.last_error.find("outside the image"), std::string::npos) << describe(outside);
  const WizardView& nan = lab.click(std::nan(""), 10.0);
  EXPECT_FALSE(nan.last_error.empty()) << describe(nan);

  // Next without views, Save before the save step, Save without a name.
  const WizardView& early = lab.run(WizardAction::next);
  EXPECT_EQ(early.step, "intrinsics");
  EXPECT_FALSE(early.last_error.empty()) << describe(early);
  EXPECT_NE(lab.run(WizardAction::save, temp_path("early.yaml")).last_error.find("cannot save"),
            std::string::npos);
  EXPECT_NE(lab.run(WizardAction::save, "").last_error.find("file name"), std::string::npos);

  // A malformed file: the engine keeps its calibration and says why.
  const std::string bad = temp_path("malformed.yaml");
  {
    std::ofstream(bad) << "%YAML:1.0\n---\nformat: \"ldv_rig_calibration\"\nversion: 1\n"
                          "intrinsics: [ 1, 2\n";
  }
  const WizardView& load = lab.run(WizardAction::load, bad);
  EXPECT_NE(load.last_error.find("malformed.yaml"), std::string::npos) << describe(load);
  EXPECT_NE(load.last_error.find("keeps its calibration"), std::string::npos) << describe(load);
  EXPECT_EQ(lab.engine->calibration().source, "scene (test)");
  const WizardView& missing = lab.run(WizardAction::load, temp_path("does_not_exist.yaml"));
  EXPECT_FALSE(missing.last_error.empty());
  EXPECT_EQ(lab.engine->calibration().source, "scene (test)");
  std::filesystem::remove(bad);

  // Abort ends the wizard; the engine still answers.
  EXPECT_FALSE(lab.run(WizardAction::abort).active);
  EXPECT_TRUE(lab.run(WizardAction::start).active);
}

// Every step through the engine, the simulator holding the board and clicking the targets.
TEST(EngineWizard, RunsEveryStepWithTheSimulatorsHandsThenSavesAndLoads) {
  Lab lab(true);
  struct LogOnFailure {  // the engine's log, for a failing run
    Lab& lab;
    ~LogOnFailure() {
      if (!::testing::Test::HasFailure() || !lab.last) return;
      for (const LogLine& l : lab.last->log)
        std::printf("%8.2f %s %s\n", l.device_time_s, l.level.c_str(), l.text.c_str());
    }
  } log_on_failure{lab};
  ASSERT_TRUE(lab.run(WizardAction::start).active);

  // Intrinsics: 3 zooms x 3 views, one Accept each (the assist tries another pose on a miss).
  double progress = 0.0;
  int accepts = 0;
  while (lab.view().step == "intrinsics" && lab.view().progress < 1.0 && accepts < 15) {
    const WizardView& v = lab.run(WizardAction::accept);
    ++accepts;
    EXPECT_NE(v.instruction.find("simulator placed the board"), std::string::npos) << describe(v);
    if (v.last_error.empty()) {
      EXPECT_GT(v.progress, progress) << describe(v);
      progress = v.progress;
    }
  }
  ASSERT_DOUBLE_EQ(lab.view().progress, 1.0) << describe(lab.view());
  const WizardView& to_extrinsics = lab.run(WizardAction::next);
  ASSERT_EQ(to_extrinsics.step, "extrinsics") << describe(to_extrinsics);
  ASSERT_EQ(to_extrinsics.residuals.size(), 3u);  // reprojection rms per zoom
  for (double r : to_extrinsics.residuals) EXPECT_LT(r, 0.5);
  EXPECT_DOUBLE_EQ(to_extrinsics.progress, 0.0);

  // A click before any board is placed: nothing to measure on.
  EXPECT_NE(lab.click(320, 240).last_error.find("Accept a board"), std::string::npos);

  // Extrinsics: a cancelled sweep (CancelCurrent stops the engine's action token) keeps the board
  // but measures no spot; then full sweeps on further boards.
  {
    std::stop_source cancelled;
    cancelled.request_stop();
    const WizardView& v = lab.run(WizardAction::accept, {}, cancelled.get_token());
    EXPECT_NE(v.last_error.find("cancelled"), std::string::npos) << describe(v);
    ASSERT_NE(lab.engine->snapshot(), nullptr);
  }
  progress = lab.view().progress;
  for (int b = 0; b < 3; ++b) {
    const WizardView& v = lab.run(WizardAction::accept);
    EXPECT_TRUE(v.last_error.empty()) << "board " << b << ": " << describe(v);
    // The spots count towards the step until it has enough (then progress stays at 1).
    EXPECT_TRUE(v.progress > progress || v.progress == 1.0) << describe(v);
    progress = v.progress;
  }
  EXPECT_DOUBLE_EQ(lab.view().progress, 1.0) << describe(lab.view());

  // The sweep's PTU moves go through the engine's interlock: with a no-go zone over the whole
  // wide view every move towards the next board is refused and no spot is added.
  lab.engine->execute(MovePtz{0.0, 0.0, 0});
  lab.engine->execute(AddNoGoZone{{0.0, 0.0, 639.0, 479.0}});
  const WizardView& blocked = lab.run(WizardAction::accept);
  EXPECT_TRUE(blocked.last_error.empty()) << describe(blocked);
  bool refused = false;
  for (const LogLine& l : lab.last->log)
    if (l.text.find("board 5: 0 spots on it, 48 in all;") != std::string::npos &&
        l.text.find("PTU moves refused") != std::string::npos)
      refused = true;
  EXPECT_TRUE(refused) << "no sweep with every move refused in the log";
  lab.engine->execute(ClearNoGoZones{});
  const WizardView& to_focus = lab.run(WizardAction::next);
  ASSERT_EQ(to_focus.step, "focus curve") << describe(to_focus);
  EXPECT_FALSE(to_focus.residuals.empty());  // per-spot reprojection of the joint solve

  // Back and forward again keeps the solved step.
  EXPECT_EQ(lab.run(WizardAction::back).step, "extrinsics");
  EXPECT_EQ(lab.run(WizardAction::next).step, "focus curve");

  // Focus curve: three targets where the simulator aims the camera and clicks, then the
  // operator's own click at the image centre, where the camera still looks at the third target.
  for (int t = 0; t < 3; ++t) {
    const WizardView& v = lab.run(WizardAction::accept);
    EXPECT_TRUE(v.last_error.empty()) << "target " << t << ": " << describe(v);
  }
  EXPECT_DOUBLE_EQ(lab.view().progress, 0.75) << describe(lab.view());
  const WizardView& clicked = lab.click(319.5, 239.5);
  EXPECT_TRUE(clicked.last_error.empty()) << describe(clicked);
  EXPECT_DOUBLE_EQ(clicked.progress, 1.0) << describe(clicked);
  const WizardView& to_validation = lab.run(WizardAction::next);
  ASSERT_EQ(to_validation.step, "validation") << describe(to_validation);
  EXPECT_EQ(to_validation.residuals.size(), 4u);  // eq. 13 fit residuals, one per sample
  for (double r : to_validation.residuals) EXPECT_LT(std::abs(r), 30.0) << "steps";

  // Validation: a click outside the image first, then the simulator's grid on the whiteboard.
  EXPECT_NE(lab.click(1e4, 1e4).last_error.find("outside the image"), std::string::npos);
  const WizardView& plane = lab.run(WizardAction::accept);
  EXPECT_DOUBLE_EQ(plane.progress, 1.0) << describe(plane);
  int grid_points = -1, missed = -1;
  for (const LogLine& l : lab.last->log)
    std::sscanf(l.text.c_str(), "calibration: validation: %d plane points, %d", &grid_points,
                &missed);
  EXPECT_GE(grid_points, 8);
  // One more, the operator's click on the whiteboard's middle (the camera looks at it).
  EXPECT_TRUE(lab.click(319.5, 239.5).last_error.empty()) << describe(lab.view());
  const WizardView& to_save = lab.run(WizardAction::next);
  ASSERT_EQ(to_save.step, "save") << describe(to_save);
  EXPECT_EQ(static_cast<int>(to_save.residuals.size()), grid_points + 1);  // plane fit, mm
  for (double r : to_save.residuals) EXPECT_LT(std::abs(r), 30.0);

  // Save: a folder that does not exist, then a real file; Load makes the engine use it.
  const WizardView& bad = lab.run(WizardAction::save, "/nonexistent-folder/ldv/calib.yaml");
  EXPECT_EQ(bad.step, "save");
  EXPECT_NE(bad.last_error.find("nonexistent-folder"), std::string::npos) << describe(bad);
  const std::string path = temp_path("calib.yaml");
  const WizardView& saved = lab.run(WizardAction::save, path);
  EXPECT_EQ(saved.step, "done") << describe(saved);
  EXPECT_TRUE(saved.last_error.empty()) << describe(saved);
  const auto file = calib::load_calibration(path);
  ASSERT_TRUE(file.ok()) << file.status().to_string();
  EXPECT_EQ(file->intrinsics.entries().size(), 3u);

  EXPECT_EQ(lab.engine->calibration().source, "scene (test)");
  const WizardView& loaded = lab.run(WizardAction::load, path);
  EXPECT_TRUE(loaded.last_error.empty()) << describe(loaded);
  const geom::RigCalibration& now = lab.engine->calibration();
  EXPECT_NE(now.source, "scene (test)");
  ASSERT_EQ(now.intrinsics.entries().size(), 3u);
  EXPECT_DOUBLE_EQ(now.intrinsics.entries()[1].intrinsics.fx_px,
                   file->intrinsics.entries()[1].intrinsics.fx_px);
  EXPECT_DOUBLE_EQ(now.focus.a, file->focus.a);
  // The recovered rig against the simulator's: the camera within 10 mm of where it is.
  const geom::RigExtrinsics truth = lab.world->rig_extrinsics();
  EXPECT_LT((now.extrinsics.camera_t_in_ldv_m - truth.camera_t_in_ldv_m).norm(), 0.01)
      << now.extrinsics.camera_t_in_ldv_m.transpose() << " vs "
      << truth.camera_t_in_ldv_m.transpose();
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace ldv::control
#endif
