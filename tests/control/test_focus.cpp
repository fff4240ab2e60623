#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fake_vibrometer.h"
#include "ldv/control/focus.h"

namespace ldv::control {
namespace {

using test::FakeCurve;
using test::FakeVibrometer;

struct Case {
  double distance_m;
  double law_offset_steps;  // true best step minus eq. 13's prediction
  FakeCurve curve;
};

FocusOutcome run(Focuser& f, const Case& c, FakeVibrometer** out_dev = nullptr,
                 std::stop_token stop = {}) {
  static std::shared_ptr<FastClock> clock;
  static std::unique_ptr<FakeVibrometer> dev;
  clock = std::make_shared<FastClock>();
  FocusRequest req;
  req.distance_m = c.distance_m;
  req.distance_error_m = 0.01 * c.distance_m;
  FakeCurve curve = c.curve;
  curve.best_step = req.law.step_for_distance(c.distance_m) + c.law_offset_steps;
  dev = std::make_unique<FakeVibrometer>(clock, curve, 7);
  if (out_dev) *out_dev = dev.get();
  return f.focus(*dev, *clock, req, stop);
}

void expect_close_to_sweep(const FocusOutcome& o, const FakeVibrometer& dev, int max_step_error,
                           double min_ratio, const std::string& what) {
  const auto [best_step, best_level] = test::sweep_best(dev);
  EXPECT_TRUE(o.status.ok()) << what << ": " << o.status.to_string();
  EXPECT_LE(std::abs(o.step - best_step), max_step_error)
      << what << ": step " << o.step << " sweep best " << best_step << " (" << o.path << ")";
  EXPECT_GE(o.level, min_ratio * best_level)
      << what << ": level " << o.level << " sweep best " << best_level << " (" << o.path << ")";
}

TEST(FitPeak, RecoversGaussianVertex) {
  std::vector<FocusSample> s;
  for (int x : {2790, 2794, 2798, 2802, 2806})
    s.push_back({x, int(std::lround(300 * std::exp(-0.5 * std::pow((x - 2799.3) / 7.0, 2))))});
  auto v = fit_peak_step(s, 512);
  ASSERT_TRUE(v.has_value());
  EXPECT_NEAR(*v, 2799.3, 0.5);
}

TEST(FitPeak, RejectsMonotoneAndSaturated) {
  std::vector<FocusSample> rising{{10, 5}, {20, 10}, {30, 20}};
  EXPECT_FALSE(fit_peak_step(rising, 512).has_value());
  std::vector<FocusSample> clipped{{10, 512}, {20, 512}, {30, 512}};
  EXPECT_FALSE(fit_peak_step(clipped, 512).has_value());
}

TEST(FastFocus, FindsPeakAcrossModelErrors) {
  auto f = make_fast_focuser();
  for (double off : {-24.0, -13.0, -5.0, 0.0, 4.0, 11.0, 19.0, 25.0}) {
    for (double d : {10.0, 30.0, 80.0}) {
      Case c{d, off, {}};
      c.curve.peak_level = 300;
      FakeVibrometer* dev = nullptr;
      const auto o = run(*f, c, &dev);
      expect_close_to_sweep(o, *dev, 2, 0.98, "offset " + std::to_string(off));
      // 14 distinct steps at most; a weak first read (the prediction far off) has the next two
      // probes read twice until a strong return shows up.
      EXPECT_LE(o.level_reads, 16) << o.path;
    }
  }
}

TEST(FastFocus, IgnoresSecondaryPeakNearThePrediction) {
  auto f = make_fast_focuser();
  // The prediction sits near a secondary peak (25 % of the main one) 26 steps off the main one:
  // the three probes only see the secondary peak.
  Case c{30.0, -21.0, {}};
  c.curve.peak_level = 300;
  c.curve.width_steps = 4;
  c.curve.secondary_offset = 26;
  c.curve.secondary_ratio = 0.25;
  c.curve.secondary_width = 3;
  FakeVibrometer* dev = nullptr;
  const auto o = run(*f, c, &dev);
  expect_close_to_sweep(o, *dev, 3, 0.98, "secondary peak");
  // The device's own sweep is not fooled here either, but costs 15 s.
  auto b = make_builtin_focuser();
  const auto ob = run(*b, c, &dev);
  EXPECT_NEAR(ob.device_time_s, 15.0, 0.5);
}

TEST(FastFocus, HeNeDipDoesNotTriggerLongSearch) {
  auto f = make_fast_focuser();
  // An untreated surface (peak 16 counts) in a cavity dip that scales the curve to 35 %.
  Case c{30.0, 9.0, {}};
  c.curve.peak_level = 16;
  c.curve.dip_factor = 0.35;
  c.curve.background = 0.3;
  FakeVibrometer* dev = nullptr;
  const auto o = run(*f, c, &dev);
  expect_close_to_sweep(o, *dev, 3, 0.98, "dip");
  EXPECT_EQ(o.path.find("device sweep"), std::string::npos) << o.path;
  EXPECT_LE(o.level_reads, 14) << o.path;
}

TEST(FastFocus, SaturatedPlateauGivesItsCentre) {
  auto f = make_fast_focuser();
  Case c{10.0, 7.0, {}};
  c.curve.peak_level = 2000;  // retro tape up close: 512 over a wide plateau
  FakeVibrometer* dev = nullptr;
  const auto o = run(*f, c, &dev);
  expect_close_to_sweep(o, *dev, 3, 1.0, "plateau");
}

TEST(FastFocus, WidensWhenThePredictionIsFarOff) {
  auto f = make_fast_focuser();
  Case c{30.0, 60.0, {}};  // e.g. a bad distance: 60 steps off, outside the +-25 window
  c.curve.peak_level = 200;
  FakeVibrometer* dev = nullptr;
  const auto o = run(*f, c, &dev);
  expect_close_to_sweep(o, *dev, 3, 0.98, "far off");
  EXPECT_NE(o.path.find("device sweep"), std::string::npos) << o.path;
}

TEST(FastFocus, NoisyUntreatedSurfaces) {
  auto f = make_fast_focuser();
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> off(-25, 25), lvl(11, 21), dist(8, 60);
  int worst_step = 0;
  for (int i = 0; i < 30; ++i) {
    Case c{dist(rng), off(rng), {}};
    c.curve.peak_level = lvl(rng);
    FakeVibrometer* dev = nullptr;
    const auto o = run(*f, c, &dev);
    const auto [bs, bl] = test::sweep_best(*dev);
    worst_step = std::max(worst_step, std::abs(o.step - bs));
    // Integer levels of 11-21 counts: the peak is a few steps wide at its top value.
    EXPECT_GE(o.level, 0.98 * bl) << "case " << i << " (" << o.path << ")";
  }
  EXPECT_LE(worst_step, 4);
}

TEST(PaperFocus, MultiScaleSearchFindsPeakWithinItsRange) {
  auto f = make_paper_focuser();
  Case c{30.0, 4.0, {}};
  c.curve.peak_level = 300;
  FakeVibrometer* dev = nullptr;
  const auto o = run(*f, c, &dev);
  expect_close_to_sweep(o, *dev, 1, 0.99, "paper");
  // 5 coarse reads and a 15-step fine window; coarse points inside the window are not re-read.
  EXPECT_GE(o.level_reads, 15) << o.path;
  EXPECT_LE(o.level_reads, 20) << o.path;
}

TEST(PaperFocus, NeedsADistance) {
  auto f = make_paper_focuser();
  auto clock = std::make_shared<FastClock>();
  FakeVibrometer dev(clock, {});
  const auto o = f->focus(dev, *clock, FocusRequest{});
  EXPECT_EQ(o.status.code(), StatusCode::invalid_argument);
}

TEST(FastFocus, StopsWhenCancelled) {
  auto f = make_fast_focuser();
  std::stop_source src;
  src.request_stop();
  Case c{30.0, 0.0, {}};
  const auto o = run(*f, c, nullptr, src.get_token());
  EXPECT_EQ(o.status.code(), StatusCode::cancelled) << o.status.to_string();
}

TEST(BuiltinFocus, TakesTheDevicesFifteenSeconds) {
  auto f = make_builtin_focuser();
  Case c{40.0, 3.0, {}};
  c.curve.peak_level = 300;
  FakeVibrometer* dev = nullptr;
  const auto o = run(*f, c, &dev);
  expect_close_to_sweep(o, *dev, 0, 1.0, "builtin");
  EXPECT_GE(o.device_time_s, 15.0);
}

}  // namespace
}  // namespace ldv::control
