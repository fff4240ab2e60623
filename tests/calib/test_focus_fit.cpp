#include <gtest/gtest.h>

#include <random>

#include "ldv/calib/focus_fit.h"

namespace ldv::calib {
namespace {

TEST(FocusFit, RecoversEq13CoefficientsFromExactSamples) {
  geom::FocusLaw truth;
  truth.a = -4.5e-5;
  truth.b = -1.47;
  std::vector<FocusSample> s;
  for (double d : {5.0, 10.0, 20.0, 40.0, 80.0, 140.0})
    s.push_back({d, truth.step_for_distance(d)});
  const FocusFit fit = fit_focus_law(s);
  ASSERT_TRUE(fit.ok()) << fit.error;
  EXPECT_NEAR(fit.law.a, truth.a, 1e-10);
  EXPECT_NEAR(fit.law.b, truth.b, 1e-6);
  EXPECT_LT(fit.max_abs_steps, 1e-6);
}

TEST(FocusFit, PaperTable2GivesTheNotesCoefficients) {
  // Table 2 built-in steps plus Fig. 4's end points (NOTES section 4).
  const std::vector<FocusSample> s = {{2.13, 893}, {10, 2581}, {20, 2769}, {30, 2837},
                                      {40, 2886},  {60, 2912}, {80, 2931}, {120, 2939},
                                      {140, 2957}, {200, 2962}};
  const FocusFit fit = fit_focus_law(s);
  ASSERT_TRUE(fit.ok()) << fit.error;
  EXPECT_NEAR(fit.law.a, -4.721e-5, 0.02e-5) << "a " << fit.law.a;
  EXPECT_NEAR(fit.law.b, -1.4685, 0.002) << "b " << fit.law.b;
  EXPECT_LT(fit.max_abs_steps, 30.0) << "max residual " << fit.max_abs_steps;
  EXPECT_EQ(fit.residuals_steps.size(), s.size());
}

TEST(FocusFit, NoisyStepsStayNearTheTruth) {
  geom::FocusLaw truth;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 2.0);
  std::vector<FocusSample> s;
  for (double d : {5.0, 8.0, 12.0, 20.0, 35.0, 60.0, 100.0})
    s.push_back({d, std::round(truth.step_for_distance(d) + noise(rng))});
  const FocusFit fit = fit_focus_law(s);
  ASSERT_TRUE(fit.ok()) << fit.error;
  for (double d : {6.0, 30.0, 90.0}) {
    EXPECT_NEAR(fit.law.step_for_distance(d), truth.step_for_distance(d), 5.0) << "at " << d;
  }
  EXPECT_LT(fit.rms_steps, 4.0);
}

TEST(FocusFit, RejectsBadInput) {
  EXPECT_FALSE(fit_focus_law({{10.0, 2581}}).ok());
  EXPECT_FALSE(fit_focus_law({{0.1, 100}, {10.0, 2581}}).ok());  // inside f_L
  EXPECT_FALSE(fit_focus_law({{5.0, 2000}, {std::nan(""), 2581}}).ok());
  EXPECT_FALSE(fit_focus_law({{5.0, 2000}, {10.0, 2000}}).ok());  // same step
}

}  // namespace
}  // namespace ldv::calib
