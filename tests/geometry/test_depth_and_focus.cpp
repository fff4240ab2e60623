#include <gtest/gtest.h>

#include <cmath>

#include "ldv/geometry/camera_model.h"
#include "ldv/geometry/depth_error.h"
#include "ldv/geometry/focus_law.h"
#include "ldv/geometry/rotation.h"

namespace ldv::geom {
namespace {

constexpr double kDepth[] = {5, 10, 30, 50, 100, 200};
constexpr double kPrintedAbs[] = {0.01, 0.03, 0.24, 0.65, 2.62, 10.46};

double round2(double x) {
  return std::round(x * 100.0) / 100.0;
}

// Table 1 from the paper's inputs (dx = 1 px, f = 27450 px, PTU 0.013 deg). The paper gives the
// baseline only as "about 1000 mm"; we infer it from the printed row (least squares on the
// relative error over 30-200 m) and then check every entry.
TEST(DepthError, ReproducesTable1) {
  DepthErrorModel m;
  m.pixel_error_px = 1.0;
  m.focal_px = 27450.0;
  m.ptu_resolution_rad = deg_to_rad(0.013);
  EXPECT_NEAR(1.0 / m.focal_px, 3.643e-5, 1e-8);  // the paper's "3.643 deg x 10^-5" is rad
  double sum = 0.0;
  for (int i = 2; i < 6; ++i) sum += kPrintedAbs[i] / (kDepth[i] * kDepth[i]);
  m.baseline_m = m.angular_error_rad() / (sum / 4.0);
  EXPECT_NEAR(m.baseline_m, 1.0, 0.01) << "implied baseline " << m.baseline_m << " m";
  for (int i = 0; i < 6; ++i) {
    const double got = m.absolute_error_m(kDepth[i]);
    if (kDepth[i] <= 10) {
      EXPECT_DOUBLE_EQ(round2(got), kPrintedAbs[i]) << kDepth[i] << " m: " << got;
    } else if (kDepth[i] == 30) {
      // Two significant digits printed: compare within the rounding of the printed value.
      EXPECT_DOUBLE_EQ(round2(got), kPrintedAbs[i]) << kDepth[i] << " m: " << got;
    } else {
      EXPECT_NEAR(got / kPrintedAbs[i], 1.0, 0.01) << kDepth[i] << " m: " << got;
    }
  }
  // The printed relative error at 50 m (1.21 %) is a misprint: its own 0.65 m is 1.30 %.
  EXPECT_NEAR(100.0 * 0.65 / 50.0, 1.30, 1e-9);
  EXPECT_NEAR(100.0 * m.relative_error(50.0), 1.31, 0.02);
}

// With the nominal B = 1 m the paper's inputs stay within 1.3 % of the printed row.
TEST(DepthError, NominalBaselineIsCloseToTable1) {
  DepthErrorModel m;
  for (int i = 2; i < 6; ++i) {
    EXPECT_NEAR(m.absolute_error_m(kDepth[i]) / kPrintedAbs[i], 1.0, 0.013) << kDepth[i] << " m";
  }
}

TEST(FocusLaw, MatchesTable2Steps) {
  const FocusLaw law;
  const double d[] = {10, 20, 30, 40, 60, 80, 120, 140};
  const double s[] = {2581, 2769, 2837, 2886, 2912, 2931, 2939, 2957};
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(law.step_for_distance(d[i]), s[i], 25.0) << d[i] << " m";
  }
  EXPECT_NEAR(law.step_for_distance(2.13), 893, 25.0);
  EXPECT_NEAR(law.step_for_distance(200), 2962, 25.0);
}

TEST(FocusLaw, RoundTripsAndDerivative) {
  const FocusLaw law;
  for (double d = 1.0; d < 300.0; d *= 1.3) {
    const double s = law.step_for_distance(d);
    EXPECT_NEAR(law.distance_for_step(s), d, 1e-9 * d * d);
    const double h = 1e-4 * d;
    const double numeric = (law.step_for_distance(d + h) - law.step_for_distance(d - h)) / (2 * h);
    EXPECT_NEAR(law.dstep_ddistance(d), numeric, 1e-5 * std::abs(numeric) + 1e-9);
  }
  EXPECT_TRUE(std::isnan(law.step_for_distance(0.1)));
  EXPECT_TRUE(std::isinf(law.distance_for_step(3300)));
}

TEST(FocusLaw, SearchOffsetIsNearlyConstantAndAboutOneStep) {
  const FocusLaw law;
  DepthErrorModel m;
  m.ptu_resolution_rad = deg_to_rad(0.012857);
  for (double d : {10.0, 30.0, 100.0}) {
    const double ds = law.search_offset_steps(d, m.angular_error_rad(), 1.0);
    EXPECT_NEAR(ds, 1.1, 0.15) << d << " m";
    // Equals the step change of an eq. 9 distance error.
    EXPECT_NEAR(ds, law.dstep_ddistance(d) * m.absolute_error_m(d), 1e-9);
  }
}

TEST(ZoomTable, InterpolatesFocalLengthInLogSpace) {
  ZoomIntrinsicsTable table;
  Intrinsics wide, tele;
  wide.fx_px = wide.fy_px = 938.0;
  tele.fx_px = tele.fy_px = 27450.0;
  table.add({0, wide, 0.1});
  table.add({16384, tele, 0.1});
  EXPECT_NEAR(table.at(8192).fx_px, std::sqrt(938.0 * 27450.0), 1e-6);
  EXPECT_DOUBLE_EQ(table.at(-5).fx_px, 938.0);
  EXPECT_DOUBLE_EQ(table.at(20000).fx_px, 27450.0);
}

TEST(CameraModel, ProjectUnprojectRoundTripWithDistortion) {
  Intrinsics k;
  k.fx_px = 900;
  k.fy_px = 905;
  k.k1 = -0.12;
  k.k2 = 0.03;
  for (double x = 10; x < 640; x += 90) {
    for (double y = 10; y < 480; y += 70) {
      const Eigen::Vector3d ray = unproject(k, {x, y});
      const auto back = project(k, ray * 7.0);
      ASSERT_TRUE(back);
      EXPECT_NEAR((*back - Eigen::Vector2d(x, y)).norm(), 0.0, 1e-6);
    }
  }
  EXPECT_FALSE(project(k, Eigen::Vector3d(0, 0, -1)));
}

}  // namespace
}  // namespace ldv::geom
