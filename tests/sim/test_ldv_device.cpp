// The simulated vibrometer through its device interface: command timing in device time, the
// built-in autofocus, level vs focus and surface, laser off, determinism.
#include <gtest/gtest.h>

#include <cmath>

#include "test_ldv_support.h"

namespace ldv::sim::test {
namespace {

// Runs the built-in autofocus to the end, polling like a host would; returns the device time.
double run_autofocus(Rig& r, AutofocusSpan span = AutofocusSpan::full) {
  const double t0 = r.clock->now_s();
  EXPECT_TRUE(r.ldv->start_autofocus(span).ok());
  for (int i = 0; i < 1000; ++i) {
    auto st = r.ldv->autofocus_status();
    EXPECT_TRUE(st.ok());
    if (st->state == AutofocusState::found || st->state == AutofocusState::failed) break;
    r.clock->sleep_for(0.1);
  }
  return r.clock->now_s() - t0;
}

TEST(LdvDevice, EveryCommandCostsARoundTrip) {
  Rig r = make_rig(1, false);
  const LevelModelParams p;
  const std::uint64_t c0 = r.ldv->commands_sent();
  double t = r.clock->now_s();
  ASSERT_TRUE(r.ldv->signal_level().ok());
  EXPECT_NEAR(r.clock->now_s() - t, p.serial_round_trip_s, 1e-9);
  t = r.clock->now_s();
  ASSERT_TRUE(r.ldv->focus_step().ok());
  ASSERT_TRUE(r.ldv->laser_on().ok());
  ASSERT_TRUE(r.ldv->velocity_range().ok());
  ASSERT_TRUE(r.ldv->signal_level_full_scale().ok());
  ASSERT_TRUE(r.ldv->focus_range().ok());
  EXPECT_NEAR(r.clock->now_s() - t, 5 * p.serial_round_trip_s, 1e-9);
  EXPECT_EQ(r.ldv->commands_sent() - c0, 6u);
  EXPECT_EQ(*r.ldv->signal_level_full_scale(), 512);
  EXPECT_EQ(r.ldv->focus_range()->max_step, 3300);
}

TEST(LdvDevice, FocusMoveCostsTravelAndSettle) {
  Rig r = make_rig(1, false);
  const LevelModelParams p;
  ASSERT_TRUE(r.ldv->set_focus_step(1000).ok());
  const double t0 = r.clock->now_s();
  ASSERT_TRUE(r.ldv->set_focus_step(1400).ok());
  const double expected =
      p.serial_round_trip_s + 400 / p.focus_motor_steps_per_s + p.focus_settle_s;
  EXPECT_NEAR(r.clock->now_s() - t0, expected, 1e-9);
  EXPECT_EQ(*r.ldv->focus_step(), 1400);
  EXPECT_EQ(r.world->beam_state_at(r.clock->now_s()).focus_step, 1400);
  // A one-step move is dominated by the round trip and the settling.
  const double t1 = r.clock->now_s();
  ASSERT_TRUE(r.ldv->set_focus_step(1401).ok());
  EXPECT_NEAR(r.clock->now_s() - t1,
              p.serial_round_trip_s + 1 / p.focus_motor_steps_per_s + p.focus_settle_s, 1e-9);
  EXPECT_EQ(r.ldv->set_focus_step(3301).code(), StatusCode::out_of_range);
  EXPECT_EQ(r.ldv->set_focus_step(-1).code(), StatusCode::out_of_range);
}

TEST(LdvDevice, LevelPeaksAtTheTrueBestStep) {
  Rig r = make_rig(3, false);
  point(r, target_centre(30, 8));  // untreated wall
  auto truth = ldv_truth(*r.ldv);
  ASSERT_TRUE(truth.has_value());
  ASSERT_TRUE(truth->hit.hit);
  ASSERT_EQ(truth->hit.surface_id, kWall30);
  EXPECT_NEAR(truth->distance_m, 30.0, 0.3);
  const int best = static_cast<int>(std::lround(truth->best_focus_step));
  EXPECT_NEAR(best, true_best_focus_step(truth->distance_m), 0.5);
  ASSERT_TRUE(r.ldv->set_focus_step(best).ok());
  const int at_best = *r.ldv->signal_level();
  ASSERT_TRUE(r.ldv->set_focus_step(best + 20).ok());
  const int off = *r.ldv->signal_level();
  EXPECT_GE(at_best, 5) << "untreated wall at 30 m, q*D = 1 m";
  EXPECT_LE(at_best, 40);
  EXPECT_LT(off, at_best / 2 + 1) << at_best << " vs " << off;
}

TEST(LdvDevice, RetroTapeFarAboveUntreated) {
  Rig r = make_rig(4, false);
  point(r, target_centre(30, -8));
  const auto t = ldv_truth(*r.ldv);
  ASSERT_TRUE(t && t->hit.hit && t->hit.surface_id == kRetro30);
  ASSERT_TRUE(r.ldv->set_focus_step(static_cast<int>(std::lround(t->best_focus_step))).ok());
  EXPECT_GE(*r.ldv->signal_level(), 505);
}

TEST(LdvDevice, AutofocusTakesAbout15sAndFindsTheBestStep) {
  Rig r = make_rig(5, false);
  for (double d : {10.0, 30.0, 80.0}) {
    point(r, d == 10   ? target_centre(10, -20)
             : d == 30 ? target_centre(30, -8)
                       : target_centre(80, 0));
    const auto t = ldv_truth(*r.ldv);
    ASSERT_TRUE(t && t->hit.hit && t->hit.optics.retro_reflective) << "D=" << d;
    const std::uint64_t c0 = r.ldv->commands_sent();
    const double dt = run_autofocus(r);
    EXPECT_GT(dt, 14.0) << "D=" << d;
    EXPECT_LT(dt, 16.0) << "D=" << d;
    EXPECT_EQ(r.ldv->autofocus_status()->state, AutofocusState::found);
    const int step = *r.ldv->focus_step();
    EXPECT_NEAR(step, t->best_focus_step, 6.0) << "D=" << d;
    const int level = *r.ldv->signal_level();
    EXPECT_NEAR(level, t->mean_level_at_best, 0.05 * t->mean_level_at_best) << "D=" << d;
    EXPECT_GT(r.ldv->commands_sent() - c0, 2u);
  }
}

TEST(LdvDevice, AutofocusSpanAndAreaAreShorterAndBusyWhileSearching) {
  Rig r = make_rig(6, false);
  point(r, target_centre(30, -8));
  const double best = ldv_truth(*r.ldv)->best_focus_step;
  ASSERT_TRUE(r.ldv->set_focus_step(static_cast<int>(best) + 50).ok());
  const double dt_small = run_autofocus(r, AutofocusSpan::small);
  const LevelModelParams p;
  EXPECT_LT(dt_small, 0.1 * p.autofocus_full_sweep_s + 1.0);
  EXPECT_NEAR(*r.ldv->focus_step(), best, 6.0);

  ASSERT_TRUE(
      r.ldv->start_autofocus_area(static_cast<int>(best) - 300, static_cast<int>(best) + 300).ok());
  EXPECT_EQ(r.ldv->autofocus_status()->state, AutofocusState::searching);
  EXPECT_EQ(r.ldv->set_focus_step(100).code(), StatusCode::busy);
  EXPECT_EQ(r.ldv->start_autofocus(AutofocusSpan::full).code(), StatusCode::busy);
  // Focus position moves during the search.
  const int s0 = *r.ldv->focus_step();
  r.clock->sleep_for(0.5);
  EXPECT_NE(*r.ldv->focus_step(), s0);
  for (int i = 0; i < 200 && r.ldv->autofocus_status()->state == AutofocusState::searching; ++i)
    r.clock->sleep_for(0.1);
  EXPECT_EQ(r.ldv->autofocus_status()->state, AutofocusState::found);
  EXPECT_NEAR(*r.ldv->focus_step(), best, 6.0);
  EXPECT_EQ(r.ldv->start_autofocus_area(10, 5).code(), StatusCode::out_of_range);
}

TEST(LdvDevice, LaserOffReadsZeroAndAutofocusFails) {
  Rig r = make_rig(7, false);
  point(r, target_centre(30, -8));
  ASSERT_TRUE(r.ldv->set_laser(false).ok());
  EXPECT_FALSE(*r.ldv->laser_on());
  EXPECT_FALSE(r.world->beam_state_at(r.clock->now_s()).laser_on);
  EXPECT_EQ(*r.ldv->signal_level(), 0);
  run_autofocus(r);
  EXPECT_EQ(r.ldv->autofocus_status()->state, AutofocusState::failed);
  ASSERT_TRUE(r.ldv->set_laser(true).ok());
  ASSERT_TRUE(r.ldv->set_focus_step(static_cast<int>(ldv_truth(*r.ldv)->best_focus_step)).ok());
  EXPECT_GT(*r.ldv->signal_level(), 500);
}

TEST(LdvDevice, SkyReadsZero) {
  Rig r = make_rig(8, false);
  point(r, rig_origin() + Eigen::Vector3d(-30, -40, 60));  // nothing there
  const auto t = ldv_truth(*r.ldv);
  ASSERT_TRUE(t.has_value());
  EXPECT_FALSE(t->hit.hit);
  EXPECT_EQ(*r.ldv->signal_level(), 0);
}

TEST(LdvDevice, VelocityRangeChoices) {
  Rig r = make_rig(9, false);
  for (double v : {1.0, 2.0, 10.0, 50.0}) {
    ASSERT_TRUE(r.ldv->set_velocity_range(v).ok());
    EXPECT_EQ(*r.ldv->velocity_range(), v);
  }
  EXPECT_EQ(r.ldv->set_velocity_range(5.0).code(), StatusCode::out_of_range);
}

TEST(LdvDevice, DeterministicPerSeed) {
  auto run = [](std::uint64_t seed) {
    Rig r = make_rig(seed, false);
    point(r, target_centre(30, 8));
    std::vector<int> levels;
    const int best = static_cast<int>(std::lround(ldv_truth(*r.ldv)->best_focus_step));
    for (int ds = -12; ds <= 12; ds += 2) {
      EXPECT_TRUE(r.ldv->set_focus_step(best + ds).ok());
      levels.push_back(*r.ldv->signal_level());
    }
    run_autofocus(r);
    levels.push_back(*r.ldv->focus_step());
    return levels;
  };
  EXPECT_EQ(run(11), run(11));
  EXPECT_NE(run(11), run(12));
}

TEST(LdvDevice, SpeckleChangesWhenTheSpotMovesAboutADiameter) {
  Rig r = make_rig(13, false);
  const Eigen::Vector3d c = target_centre(30, 8);
  point(r, c);
  const auto t0 = ldv_truth(*r.ldv);
  const LevelModelParams p;
  const double diam = spot_diameter_m(t0->distance_m, 0, p);
  // Truth levels at the best step along a line on the wall: smooth within a fraction of a spot,
  // different after a few spots.
  std::vector<double> level;
  const Eigen::Vector3d u = Eigen::Vector3d::UnitY().cross((rig_origin() - c).normalized());
  for (int i = 0; i < 200; ++i) {
    const geom::PanTilt a = aim_at(*r.world, c + u * (i * 0.1 * diam));
    level.push_back(ldv_truth_for(*r.world, p, 13, a.pan_rad, a.tilt_rad,
                                  static_cast<int>(std::lround(t0->best_focus_step)), 0)
                        .true_level);
  }
  double small_steps = 0, big_steps = 0;
  for (int i = 0; i + 30 < 200; ++i) {
    small_steps += std::abs(level[i + 1] - level[i]);
    big_steps += std::abs(level[i + 30] - level[i]);
  }
  EXPECT_GT(big_steps, 4 * small_steps) << small_steps << " " << big_steps;
}

}  // namespace
}  // namespace ldv::sim::test
