#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <utility>

#include "ldv/calib/calibration_file.h"
#include "ldv/calib/synthetic.h"

namespace ldv::calib {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("ldv_calib_test_" + name)).string();
}

geom::RigCalibration sample() {
  const synthetic::Setup s = synthetic::make_setup(1);
  geom::RigCalibration c;
  c.extrinsics = s.truth;
  c.intrinsics = s.intrinsics;
  c.focus.a = -4.7e-5;
  c.focus.b = -1.47;
  c.spot_pixel_error_px = 0.3;
  c.ptu_resolution_rad = 2.24e-4;
  c.source = "unit test";
  return c;
}

std::string read(const std::string& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void write(const std::string& p, const std::string& text) {
  std::ofstream(p) << text;
}

void replace(std::string* s, const std::string& from, const std::string& to) {
  const size_t i = s->find(from);
  ASSERT_NE(i, std::string::npos) << from;
  s->replace(i, from.size(), to);
}

TEST(CalibrationFile, RoundTripsEveryField) {
  const geom::RigCalibration c = sample();
  const std::string p = temp_path("roundtrip.yaml");
  CalibrationMetadata meta{"sim-ptz", "sim-ptu", "sim-ldv", "2026-12-13T10:00:00Z", "n"};
  ASSERT_TRUE(save_calibration(p, c, meta).ok());
  CalibrationMetadata back_meta;
  const auto back = load_calibration(p, &back_meta);
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  EXPECT_NEAR((back->extrinsics.camera_r0 - c.extrinsics.camera_r0).norm(), 0, 1e-12);
  EXPECT_NEAR((back->extrinsics.ptu_r0 - c.extrinsics.ptu_r0).norm(), 0, 1e-12);
  EXPECT_NEAR((back->extrinsics.camera_t_in_ldv_m - c.extrinsics.camera_t_in_ldv_m).norm(), 0,
              1e-12);
  EXPECT_NEAR((back->extrinsics.ptu_t_in_ldv_m - c.extrinsics.ptu_t_in_ldv_m).norm(), 0, 1e-12);
  EXPECT_NEAR((back->extrinsics.mirror_normal_in_ptu - c.extrinsics.mirror_normal_in_ptu).norm(), 0,
              1e-12);
  EXPECT_DOUBLE_EQ(back->extrinsics.mirror_offset_in_ptu_m, c.extrinsics.mirror_offset_in_ptu_m);
  ASSERT_EQ(back->intrinsics.entries().size(), c.intrinsics.entries().size());
  for (size_t i = 0; i < c.intrinsics.entries().size(); ++i) {
    const auto& a = back->intrinsics.entries()[i];
    const auto& b = c.intrinsics.entries()[i];
    EXPECT_EQ(a.zoom_position, b.zoom_position);
    EXPECT_DOUBLE_EQ(a.intrinsics.fx_px, b.intrinsics.fx_px);
    EXPECT_DOUBLE_EQ(a.intrinsics.k1, b.intrinsics.k1);
    EXPECT_EQ(a.intrinsics.width_px, b.intrinsics.width_px);
  }
  EXPECT_DOUBLE_EQ(back->focus.a, c.focus.a);
  EXPECT_DOUBLE_EQ(back->focus.b, c.focus.b);
  EXPECT_EQ(back->focus.max_step, c.focus.max_step);
  EXPECT_DOUBLE_EQ(back->spot_pixel_error_px, 0.3);
  EXPECT_DOUBLE_EQ(back->ptu_resolution_rad, 2.24e-4);
  EXPECT_EQ(back_meta.camera_name, "sim-ptz");
  // Units are in the key names.
  const std::string text = read(p);
  for (const char* key : {"camera_t_in_ldv_m", "mirror_offset_in_ptu_m", "fx_px", "lens_focal_m",
                          "ptu_resolution_rad", "format_version"})
    EXPECT_NE(text.find(key), std::string::npos) << key;
}

struct BadCase {
  const char* name;
  const char* from;
  const char* to;
  const char* expect;  // substring of the error
};

TEST(CalibrationFile, MalformedFilesGiveClearErrors) {
  const std::string good = temp_path("good.yaml");
  ASSERT_TRUE(save_calibration(good, sample()).ok());
  const std::string text = read(good);
  const BadCase cases[] = {
      {"version", "format_version: 1", "format_version: 7", "format_version 7"},
      {"format", "format: ldv_rig_calibration", "format: something_else", "format is"},
      {"missing_key", "mirror_offset_in_ptu_m:", "mirror_offset_typo:", "mirror_offset_in_ptu_m"},
      {"not_number", "spot_pixel_error_px: ", "spot_pixel_error_px: \"abc\" #",
       "spot_pixel_error_px"},
      {"zero_focal", "fx_px: 938.", "fx_px: -1.", "fx_px"},
      {"focus_range", "min_step: 0", "min_step: 5000", "min_step"},
      // A garbled matrix header (from fuzz_calibration_file: OpenCV asked for 48 GB for it).
      {"garbled_rows", "rows: 3", "rows:iiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiii 3", "camera_r0"},
      {"four_rows", "rows: 3", "rows: 4", "camera_r0"},
  };
  for (const BadCase& bc : cases) {
    std::string t = text;
    replace(&t, bc.from, bc.to);
    const std::string p = temp_path(std::string(bc.name) + ".yaml");
    write(p, t);
    const auto r = load_calibration(p);
    ASSERT_FALSE(r.ok()) << bc.name;
    EXPECT_NE(r.status().message().find(bc.expect), std::string::npos)
        << bc.name << ": " << r.status().message();
    EXPECT_NE(r.status().message().find(p), std::string::npos)
        << "names the file: " << r.status().message();
  }
}

TEST(CalibrationFile, RejectsNonRotationsAndNonUnitNormals) {
  geom::RigCalibration c = sample();
  c.extrinsics.camera_r0(0, 0) += 0.1;
  const std::string p = temp_path("skew.yaml");
  ASSERT_TRUE(save_calibration(p, c).ok());
  auto r = load_calibration(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("extrinsics.camera_r0"), std::string::npos)
      << r.status().message();
  c = sample();
  c.extrinsics.mirror_normal_in_ptu *= 2.0;
  ASSERT_TRUE(save_calibration(p, c).ok());
  r = load_calibration(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("unit"), std::string::npos) << r.status().message();
}

TEST(CalibrationFile, MissingAndGarbageFiles) {
  auto r = load_calibration(temp_path("does_not_exist.yaml"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::io_error);
  const std::string p = temp_path("garbage.yaml");
  write(p, "%YAML:1.0\n---\nformat: [unclosed\n  ::: }\n");
  r = load_calibration(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(p), std::string::npos) << r.status().message();
}

// Inputs the fuzzer found (tests/fuzz/corpus/fuzz_calibration_file/regression_*): an allocation
// of 48 GB and an uncaught std::length_error inside OpenCV's parser. Each is an error naming the
// file now, never an exception or an abort.
TEST(CalibrationFile, FuzzerRegressionInputsAreErrors) {
  const std::filesystem::path dir =
      std::filesystem::path(LDV_SOURCE_DIR) / "tests/fuzz/corpus/fuzz_calibration_file";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().filename().string().rfind("regression_", 0) != 0) continue;
    ++n;
    Result<geom::RigCalibration> r = Status(StatusCode::io_error, "not run");
    EXPECT_NO_THROW(r = load_calibration(e.path().string())) << e.path();
    ASSERT_FALSE(r.ok()) << e.path();
    EXPECT_NE(r.status().message().find(e.path().string()), std::string::npos)
        << r.status().message();
  }
  EXPECT_GE(n, 2);
}

// Shapes on which OpenCV 4.6's YAML reader spins forever (each checked against it alone): a
// second document after a first collection that ends early. Each is refused, naming the line.
TEST(CalibrationFile, FilesOpenCvWouldHangOnAreRefusedFirst) {
  const std::pair<const char*, const char*> cases[] = {
      {"%YAML:1.0\n--- a: 1\nxx--\n", "line 2: nothing may follow '---'"},
      {"%YAML:1.0\n---\nformat: x\n...\n-x\n", "line 4: a second YAML document"},
      {"%YAML:1.0\n---\n  format: x\nxx--\n", "line 3: the calibration must be a map"},
      {"%YAML:1.0\n---\n{a: 1}\nxx--\n", "line 3: the calibration must be a map"},
      {"%YAML:1.0\n---\nformat: x\n---\n-x\n", "line 4: a second YAML document"},
  };
  for (const auto& [text, why] : cases) {
    const std::string p = temp_path("shape.yaml");
    write(p, text);
    auto r = load_calibration(p);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_EQ(r.status().code(), StatusCode::invalid_argument) << text;
    EXPECT_NE(r.status().message().find(p + "' " + why), std::string::npos) << r.status().message();
  }
  // The writer's own shape still loads, with comments and blank lines around the marker.
  const std::string p = temp_path("commented.yaml");
  ASSERT_TRUE(save_calibration(p, sample()).ok());
  std::ifstream in(p);
  std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  body.insert(body.find("---"), "# a comment\n\n");
  write(p, body);
  auto r = load_calibration(p);
  EXPECT_TRUE(r.ok()) << r.status().to_string();
}

TEST(CalibrationFile, MismatchedDevicesAreReported) {
  const geom::RigCalibration c = sample();
  CalibrationMetadata meta{"sim-ptz", "sim-ptu", "sim-ldv", "", ""};
  DeviceExpectations dev;
  dev.image_width_px = 640;
  dev.image_height_px = 480;
  dev.focus_min_step = 0;
  dev.focus_max_step = 3300;
  dev.camera_name = "sim-ptz";
  EXPECT_TRUE(check_calibration_matches(c, meta, dev).ok());
  dev.image_width_px = 1920;
  Status s = check_calibration_matches(c, meta, dev);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("1920"), std::string::npos) << s.message();
  dev.image_width_px = 640;
  dev.camera_name = "EVI-D70";
  s = check_calibration_matches(c, meta, dev);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("EVI-D70"), std::string::npos) << s.message();
  dev.camera_name.reset();
  dev.focus_max_step = 4095;
  s = check_calibration_matches(c, meta, dev);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("4095"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace ldv::calib
