// The LDV model's pure functions against NOTES sections 4-5 (Table 2, Fig. 4, Table 4).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ldv/sim/ldv_model.h"

namespace ldv::sim {
namespace {

SurfaceOptics retro() {
  return {true, 186.0};
}
SurfaceOptics untreated(double q_d = 1.0) {
  return {false, q_d};
}

TEST(LdvFocusLaw, PassesThroughTable2AndFig4Points) {
  for (const FocusPoint& p : builtin_focus_table())
    EXPECT_NEAR(true_best_focus_step(p.distance_m), p.step, 1e-6) << "D=" << p.distance_m;
  EXPECT_NEAR(true_best_focus_step(10), 2581, 1e-6);
  EXPECT_NEAR(true_best_focus_step(140), 2957, 1e-6);
}

TEST(LdvFocusLaw, MonotoneInDistanceAndClamped) {
  double prev = -1;
  for (double d = 1.0; d < 2000.0; d *= 1.01) {
    const double s = true_best_focus_step(d);
    EXPECT_GE(s, prev - 1e-9) << "D=" << d;
    EXPECT_GE(s, kLdvMinStep);
    EXPECT_LE(s, kLdvMaxStep);
    prev = s;
  }
  EXPECT_TRUE(std::isnan(true_best_focus_step(0.0)));
}

TEST(LdvFocusLaw, CustomTableOverridesBuiltin) {
  const std::vector<FocusPoint> table{{5, 1000}, {50, 2000}};
  EXPECT_NEAR(true_best_focus_step(5, table), 1000, 1e-9);
  EXPECT_NEAR(true_best_focus_step(50, table), 2000, 1e-9);
  const double mid = true_best_focus_step(10, table);
  EXPECT_GT(mid, 1000);
  EXPECT_LT(mid, 2000);
}

TEST(LdvLevel, RetroTapeLevelVsDistanceMatchesTable2) {
  const LevelModelParams p;
  const double distances[] = {10, 20, 30, 40, 60, 80, 120, 140};
  const double printed[] = {512, 512, 512, 512, 489, 463, 410, 377};
  for (int i = 0; i < 8; ++i) {
    const double d = distances[i];
    const double level = mean_signal_level(d, retro(), true_best_focus_step(d), 1.0, p);
    EXPECT_NEAR(level, printed[i], 0.025 * printed[i]) << "D=" << d;
  }
  EXPECT_GE(mean_signal_level(40, retro(), true_best_focus_step(40), 1.0, p), 507);
}

TEST(LdvLevel, UntreatedAt30mReadsLikeTable4) {
  const LevelModelParams p;
  const double best = true_best_focus_step(30);
  const double low = mean_signal_level(30, untreated(0.7), best, 1.0, p);
  const double high = mean_signal_level(30, untreated(1.3), best, 1.0, p);
  EXPECT_GT(low, 10) << low;
  EXPECT_LT(high, 25) << high;
  // Retro tape returns far more than an untreated surface at the same distance.
  EXPECT_GT(mean_signal_level(30, retro(), best, 1.0, p), 20 * high);
}

TEST(LdvLevel, PeaksAtBestFocusAndFallsOffWithin10Steps) {
  const LevelModelParams p;
  for (double d : {6.2, 30.0, 100.0}) {
    const double best = true_best_focus_step(d);
    const double peak = mean_signal_level(d, untreated(), best, 1.0, p);
    for (int ds = -40; ds <= 40; ++ds)
      EXPECT_LE(mean_signal_level(d, untreated(), best + ds, 1.0, p), peak + 1e-12);
    EXPECT_LT(mean_signal_level(d, untreated(), best + 10, 1.0, p), 0.1 * peak) << "D=" << d;
    EXPECT_LT(mean_signal_level(d, untreated(), best - 10, 1.0, p), 0.1 * peak) << "D=" << d;
    EXPECT_GT(mean_signal_level(d, untreated(), best + 3, 1.0, p), 0.6 * peak) << "D=" << d;
  }
}

TEST(LdvLevel, RetroTapeSaturatesAroundBestFocusAtShortRange) {
  const LevelModelParams p;
  const double best = true_best_focus_step(10);
  EXPECT_NEAR(mean_signal_level(10, retro(), best, 1.0, p), 512, 0.5);
  EXPECT_GT(mean_signal_level(10, retro(), best + 4, 1.0, p), 505);
  EXPECT_LT(mean_signal_level(10, retro(), best + 15, 1.0, p), 300);
}

TEST(LdvLevel, IncidenceMattersForDiffuseNotForRetro) {
  const LevelModelParams p;
  const double best = true_best_focus_step(30);
  const double u0 = mean_signal_level(30, untreated(), best, 1.0, p);
  const double u60 = mean_signal_level(30, untreated(), best, 0.5, p);
  EXPECT_NEAR(u60 / u0, 0.5, 0.02);
  const double r0 = mean_signal_level(120, retro(), true_best_focus_step(120), 1.0, p);
  const double r60 = mean_signal_level(120, retro(), true_best_focus_step(120), 0.5, p);
  EXPECT_GT(r60 / r0, 0.85);
}

TEST(LdvLevel, HenePatternHasMaximaEvery204mm) {
  LevelModelParams p;
  p.hene_pattern = true;
  p.hene_dip_depth = 0.4;
  for (int k = 50; k < 60; ++k) {
    const double dmax = k * 0.204;
    EXPECT_NEAR(hene_visibility(dmax, p), 1.0, 1e-9);
    EXPECT_NEAR(hene_visibility(dmax + 0.102, p), 0.6, 1e-9);
  }
  p.hene_pattern = false;
  EXPECT_EQ(hene_visibility(10.3, p), 1.0);
}

TEST(LdvLevel, QuantisedReadingsWithReadNoise) {
  const LevelModelParams p;
  EXPECT_EQ(quantise_level(12.4, 0.0, p), 12);
  EXPECT_EQ(quantise_level(700, 0.0, p), 512);
  EXPECT_EQ(quantise_level(0.1, -3.0, p), 0);
  EXPECT_EQ(quantise_level(12.0, 1.0, p),
            static_cast<int>(std::lround(12.0 + p.read_noise_counts)));
}

TEST(LdvSpeckle, MeanOneSmoothWithinASpotIndependentAcrossSpots) {
  const LevelModelParams p;
  const double d = 30.0;
  const double diam = spot_diameter_m(d, 0, p);
  EXPECT_NEAR(diam, 2 * 633e-9 * 30 / (M_PI * 0.004), 1e-9);
  double sum = 0, sum_near = 0, sum_far = 0, var = 0;
  const int n = 4000;
  std::vector<double> a(n), b_near(n), b_far(n);
  for (int i = 0; i < n; ++i) {
    SpotContext s{7, 3, Eigen::Vector3d(0.37 * i, 1.1, 30.0)};
    a[i] = speckle_factor(s, d, 2837, false, p);
    SpotContext s_near = s, s_far = s;
    s_near.point_world.x() += 0.05 * diam;
    s_far.point_world.x() += 5.0 * diam;
    b_near[i] = speckle_factor(s_near, d, 2837, false, p);
    b_far[i] = speckle_factor(s_far, d, 2837, false, p);
    sum += a[i];
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 1.0, 0.03);
  auto corr = [&](const std::vector<double>& b) {
    double mb = 0;
    for (double v : b) mb += v / n;
    double sab = 0, saa = 0, sbb = 0;
    for (int i = 0; i < n; ++i) {
      sab += (a[i] - mean) * (b[i] - mb);
      saa += (a[i] - mean) * (a[i] - mean);
      sbb += (b[i] - mb) * (b[i] - mb);
    }
    return sab / std::sqrt(saa * sbb);
  };
  for (double v : a) var += (v - mean) * (v - mean) / n;
  EXPECT_GT(std::sqrt(var), 0.12);  // diffuse surfaces fade
  EXPECT_GT(corr(b_near), 0.95) << "a twentieth of a spot apart";
  EXPECT_LT(std::abs(corr(b_far)), 0.1) << "five spots apart";
  (void)sum_near;
  (void)sum_far;
}

TEST(LdvSpeckle, RetroTapeIsSteady) {
  const LevelModelParams p;
  for (int i = 0; i < 200; ++i) {
    SpotContext s{1, 2, Eigen::Vector3d(0.013 * i, 0, 80)};
    const double f = speckle_factor(s, 80, 2931, true, p);
    EXPECT_GT(f, 0.85);
    EXPECT_LT(f, 1.15);
  }
}

TEST(LdvSecondaryPeaks, WeakerThanTheMainPeakAndSeeded) {
  LevelModelParams p;
  p.speckle_sigma_diffuse = 0.0;  // the peak structure itself (speckle may tip the balance)
  int with_peaks = 0;
  for (int i = 0; i < 100; ++i) {
    SpotContext s{11, 4, Eigen::Vector3d(0.3 * i, 0, 30)};
    const auto peaks = secondary_peaks(s, p);
    EXPECT_LE(static_cast<int>(peaks.size()), p.max_secondary_peaks);
    for (const SecondaryPeak& k : peaks) {
      EXPECT_GE(std::abs(k.offset_steps), p.secondary_min_offset_steps);
      EXPECT_LE(std::abs(k.offset_steps), p.secondary_max_offset_steps);
      EXPECT_GE(k.relative_q, p.secondary_min_relative_q);
      EXPECT_LE(k.relative_q, p.secondary_max_relative_q);
    }
    if (!peaks.empty()) ++with_peaks;
    if (peaks.size() == 1) {  // two peaks may overlap; check the shape of a lone one
      // The level has a local maximum near the secondary peak, below the main peak.
      const double best = true_best_focus_step(30);
      const SurfaceOptics o = untreated();
      const double main = true_signal_level(30, o, best, 1, s, p);
      const double off = best + peaks[0].offset_steps;
      const double sec = true_signal_level(30, o, off, 1, s, p);
      EXPECT_GT(sec, true_signal_level(30, o, off + 8, 1, s, p));
      EXPECT_GT(sec, true_signal_level(30, o, off - 8, 1, s, p));
      EXPECT_LT(sec, main * 0.6 + 1);
    }
    // Same spot, same peaks.
    EXPECT_EQ(secondary_peaks(s, p).size(), peaks.size());
  }
  EXPECT_GT(with_peaks, 30);
  EXPECT_LT(with_peaks, 100);
}

TEST(LdvNoiseFloor, FromRetroTapeToUntreated) {
  const LevelModelParams p;
  EXPECT_NEAR(velocity_noise_density(512, 1, p), 0.02e-6, 0.002e-6);
  for (double level : {11.0, 15.0, 21.0}) {
    const double n = velocity_noise_density(level, 1, p);
    EXPECT_GT(n, 0.5e-6) << level;
    EXPECT_LT(n, 1.6e-6) << level;
  }
  double prev = 1e9;
  for (double level = 1; level <= 512; level += 1) {
    const double n = velocity_noise_density(level, 1, p);
    EXPECT_LE(n, prev);
    prev = n;
  }
  EXPECT_GT(velocity_noise_density(512, 50, p), velocity_noise_density(512, 1, p));
}

TEST(LdvSpeckleEvents, RateRisesAtLowLevelAndWhileMoving) {
  const LevelModelParams p;
  EXPECT_LT(speckle_event_rate_hz(512, 0, 0.003, p), 1e-6);
  EXPECT_GT(speckle_event_rate_hz(12, 0, 0.003, p), 1.0);
  EXPECT_GT(speckle_event_rate_hz(512, 0.3, 0.003, p), 40.0);
  EXPECT_LE(speckle_event_rate_hz(0, 1000, 0.003, p), p.max_event_rate_hz);
}

TEST(LdvParams, FromJsonOverridesAndNamesBadKeys) {
  const LevelModelParams p = LevelModelParams::from_json(
      R"({"hene_pattern": true, "read_noise_counts": 1.5})", "lab.json");
  EXPECT_TRUE(p.hene_pattern);
  EXPECT_EQ(p.read_noise_counts, 1.5);
  try {
    (void)LevelModelParams::from_json(R"({"focus_sigma": 3})", "lab.json");
    FAIL() << "unknown key accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("lab.json:devices.ldv.focus_sigma"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)LevelModelParams::from_json(R"({"read_noise_counts": -1})", "x"), SceneError);
  EXPECT_THROW((void)LevelModelParams::from_json(R"({"hene_pattern": 3})", "x"), SceneError);
}

}  // namespace
}  // namespace ldv::sim
