#include "ldv/calib/calibration_file.h"

#include <Eigen/Dense>
#include <cctype>
#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>

namespace ldv::calib {
namespace {

cv::Mat to_mat(const Eigen::Matrix3d& r) {
  cv::Mat m(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m.at<double>(i, j) = r(i, j);
  return m;
}

void write_vec3(cv::FileStorage& fs, const std::string& key, const Eigen::Vector3d& v) {
  fs << key << "[" << v.x() << v.y() << v.z() << "]";
}

// Reader that remembers the first error with the key path and file name.
class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}
  bool failed() const { return !error_.empty(); }
  Status status() const { return Status(StatusCode::invalid_argument, error_); }
  void fail(const std::string& key, const std::string& what) {
    if (error_.empty()) error_ = "calibration file '" + path_ + "': key '" + key + "' " + what;
  }

  double number(const cv::FileNode& parent, const std::string& key, const std::string& where) {
    const cv::FileNode n = parent[key];
    const std::string full = where + key;
    if (n.empty() || n.isNone()) {
      fail(full, "is missing");
      return 0.0;
    }
    if (!n.isReal() && !n.isInt()) {
      fail(full, "must be a number");
      return 0.0;
    }
    const double v = static_cast<double>(n);
    if (!std::isfinite(v)) fail(full, "is not finite");
    return v;
  }
  int integer(const cv::FileNode& parent, const std::string& key, const std::string& where) {
    const cv::FileNode n = parent[key];
    if (n.empty() || !n.isInt()) {
      fail(where + key, n.empty() ? "is missing" : "must be an integer");
      return 0;
    }
    return static_cast<int>(n);
  }
  std::string text(const cv::FileNode& parent, const std::string& key, bool required) {
    const cv::FileNode n = parent[key];
    if (n.empty() || n.isNone()) {
      if (required) fail(key, "is missing");
      return {};
    }
    if (!n.isString()) {
      fail(key, "must be a string");
      return {};
    }
    return static_cast<std::string>(n);
  }
  Eigen::Vector3d vec3(const cv::FileNode& parent, const std::string& key,
                       const std::string& where) {
    const cv::FileNode n = parent[key];
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    if (n.empty() || !n.isSeq() || n.size() != 3) {
      fail(where + key, n.empty() ? "is missing" : "must be a sequence of 3 numbers");
      return v;
    }
    for (int i = 0; i < 3; ++i) {
      const cv::FileNode e = n[i];
      if (!e.isReal() && !e.isInt()) {
        fail(where + key, "must be a sequence of 3 numbers");
        return v;
      }
      v(i) = static_cast<double>(e);
      if (!std::isfinite(v(i))) fail(where + key, "has a non-finite entry");
    }
    return v;
  }
  Eigen::Matrix3d rotation(const cv::FileNode& parent, const std::string& key,
                           const std::string& where) {
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    const cv::FileNode n = parent[key];
    if (n.empty() || !n.isMap()) {
      fail(where + key, n.empty() ? "is missing" : "must be a 3x3 opencv-matrix");
      return r;
    }
    // The header is checked before OpenCV reads the matrix: it allocates rows x cols as given,
    // and a garbled "rows" made it ask for 48 GB (found by fuzz_calibration_file).
    const cv::FileNode rows = n["rows"], cols = n["cols"], data = n["data"];
    if (!rows.isInt() || !cols.isInt() || int(rows) != 3 || int(cols) != 3 || !data.isSeq() ||
        data.size() != 9) {
      fail(where + key, "must be a 3x3 opencv-matrix (rows: 3, cols: 3, 9 data values)");
      return r;
    }
    cv::Mat m;
    try {
      n >> m;
    } catch (const cv::Exception&) {
      fail(where + key, "must be a 3x3 opencv-matrix");
      return r;
    }
    if (m.rows != 3 || m.cols != 3 || m.channels() != 1) {
      fail(where + key, "must be 3x3");
      return r;
    }
    m.convertTo(m, CV_64F);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r(i, j) = m.at<double>(i, j);
    if (!r.allFinite() || (r * r.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
        r.determinant() < 0.0) {
      fail(where + key, "is not a rotation (orthonormal, det +1, to 1e-6)");
    }
    return r;
  }

 private:
  std::string path_;
  std::string error_;
};

}  // namespace

Status save_calibration(const std::string& path, const geom::RigCalibration& c,
                        const CalibrationMetadata& meta) {
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) {
      return Status(StatusCode::io_error, "cannot write calibration file '" + path + "'");
    }
    fs << "format" << kCalibrationFormat;
    fs << "format_version" << kCalibrationFormatVersion;
    fs << "source" << c.source;
    fs << "created_utc" << meta.created_utc;
    fs << "devices"
       << "{"
       << "camera" << meta.camera_name << "ptu" << meta.ptu_name << "ldv" << meta.ldv_name << "}";
    const geom::RigExtrinsics& e = c.extrinsics;
    fs << "extrinsics"
       << "{";
    fs << "camera_r0" << to_mat(e.camera_r0);
    write_vec3(fs, "camera_t_in_ldv_m", e.camera_t_in_ldv_m);
    fs << "ptu_r0" << to_mat(e.ptu_r0);
    write_vec3(fs, "ptu_t_in_ldv_m", e.ptu_t_in_ldv_m);
    write_vec3(fs, "mirror_normal_in_ptu", e.mirror_normal_in_ptu);
    fs << "mirror_offset_in_ptu_m" << e.mirror_offset_in_ptu_m;
    fs << "}";
    fs << "intrinsics"
       << "[";
    for (const geom::ZoomIntrinsics& z : c.intrinsics.entries()) {
      const geom::Intrinsics& k = z.intrinsics;
      fs << "{"
         << "zoom_position" << z.zoom_position << "fx_px" << k.fx_px << "fy_px" << k.fy_px
         << "cx_px" << k.cx_px << "cy_px" << k.cy_px << "k1" << k.k1 << "k2" << k.k2 << "width_px"
         << k.width_px << "height_px" << k.height_px << "reprojection_rms_px"
         << z.reprojection_rms_px << "}";
    }
    fs << "]";
    fs << "focus"
       << "{"
       << "a_per_step" << c.focus.a << "b_ln_m" << c.focus.b << "lens_focal_m"
       << c.focus.lens_focal_m << "min_step" << c.focus.min_step << "max_step" << c.focus.max_step
       << "}";
    fs << "error_model"
       << "{"
       << "spot_pixel_error_px" << c.spot_pixel_error_px << "ptu_resolution_rad"
       << c.ptu_resolution_rad << "}";
    fs << "notes" << meta.notes;
    fs.release();
  } catch (const cv::Exception& ex) {
    return Status(StatusCode::io_error,
                  "cannot write calibration file '" + path + "': " + ex.what());
  }
  return {};
}

namespace {
// OpenCV 4.6's YAML reader loops forever on some malformed files (fuzz_calibration_file):
//  - a "%YAML" directive other than the exact 1.x forms (a first line of "%YAML:1.0785492213e-03");
//  - anything after the first document: when the first collection ends before the end of the
//    file, the reader skips three characters as if they were "---" and then spins on a '-' that
//    does not begin "---" ("--- a: 1\nxx--", "...\n-x", a root indented or in braces).
// Calibration files are one block map whose keys start in column 0, after "%YAML:1.0" and "---"
// (as save_calibration writes them): that map ends only at the end of the file, so the reader
// never reaches a second document. Files of any other shape are refused before OpenCV sees them.
constexpr std::size_t kMaxCalibrationBytes = 1 << 20;  // the files are a few kB
constexpr std::size_t kMaxLineChars = 1000;            // within the reader's line buffer

Status check_yaml_shape(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {StatusCode::io_error, "cannot open calibration file '" + path + "'"};
  const auto refuse = [&](int line, const std::string& why) {
    return Status(StatusCode::invalid_argument,
                  "calibration file '" + path + "' line " + std::to_string(line) + ": " + why);
  };
  std::string line;
  bool root_seen = false;
  std::size_t bytes = 0;
  for (int n = 1; std::getline(in, line); ++n) {
    bytes += line.size() + 1;
    if (bytes > kMaxCalibrationBytes)
      return refuse(n, "the file is over " + std::to_string(kMaxCalibrationBytes) +
                           " bytes; a calibration file is a few kB");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.size() > kMaxLineChars)
      return refuse(n, std::to_string(line.size()) + " characters long (at most " +
                           std::to_string(kMaxLineChars) + ")");
    if (n == 1 && line.rfind("%YAML", 0) == 0 && line != "%YAML:1.0" && line != "%YAML 1.0")
      return refuse(n, "'" + line.substr(0, 40) + "' is not the directive '%YAML:1.0'");
    if (root_seen) {
      if (line.rfind("---", 0) == 0 || line.rfind("...", 0) == 0)
        return refuse(n, "a second YAML document ('" + line.substr(0, 3) +
                             "') is not part of a calibration file");
      continue;
    }
    const std::size_t first = line.find_first_not_of(' ');
    if (first == std::string::npos || line[first] == '#') continue;  // blank or a comment
    if (n == 1 && line[0] == '%') continue;                          // the directive
    if (line.rfind("---", 0) == 0) {
      const std::size_t rest = line.find_first_not_of(' ', 3);
      if (rest != std::string::npos && line[rest] != '#')
        return refuse(n, "nothing may follow '---' on its line");
      continue;
    }
    const unsigned char c = static_cast<unsigned char>(line[0]);
    if (!(std::isalnum(c) || c == '_'))
      return refuse(n, "the calibration must be a map whose keys start in column 0 (found '" +
                           line.substr(0, 20) + "')");
    root_seen = true;
  }
  return {};
}

Result<geom::RigCalibration> load_unguarded(const std::string& path, CalibrationMetadata* meta) {
  if (Status s = check_yaml_shape(path); !s.ok()) return s;
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML)) {
      return Status(StatusCode::io_error, "cannot open calibration file '" + path + "'");
    }
  } catch (const cv::Exception& ex) {
    return Status(StatusCode::invalid_argument,
                  "calibration file '" + path + "' is not valid YAML: " + ex.err);
  }
  Reader rd(path);
  const cv::FileNode root = fs.root();
  const std::string format = rd.text(root, "format", true);
  if (rd.failed()) return rd.status();
  if (format != kCalibrationFormat) {
    return Status(StatusCode::invalid_argument, "calibration file '" + path + "': format is '" +
                                                    format + "', expected '" + kCalibrationFormat +
                                                    "'");
  }
  const int version = rd.integer(root, "format_version", "");
  if (rd.failed()) return rd.status();
  if (version != kCalibrationFormatVersion) {
    return Status(StatusCode::invalid_argument,
                  "calibration file '" + path + "': format_version " + std::to_string(version) +
                      " is not supported (this build reads version " +
                      std::to_string(kCalibrationFormatVersion) + ")");
  }
  geom::RigCalibration c;
  c.source = rd.text(root, "source", false);
  if (c.source.empty()) c.source = path;
  CalibrationMetadata m;
  m.created_utc = rd.text(root, "created_utc", false);
  m.notes = rd.text(root, "notes", false);
  const cv::FileNode dev = root["devices"];
  if (dev.isMap()) {
    m.camera_name = rd.text(dev, "camera", false);
    m.ptu_name = rd.text(dev, "ptu", false);
    m.ldv_name = rd.text(dev, "ldv", false);
  }

  const cv::FileNode ex = root["extrinsics"];
  if (ex.empty() || !ex.isMap()) {
    rd.fail("extrinsics", ex.empty() ? "is missing" : "must be a map");
    return rd.status();
  }
  geom::RigExtrinsics& e = c.extrinsics;
  e.camera_r0 = rd.rotation(ex, "camera_r0", "extrinsics.");
  e.camera_t_in_ldv_m = rd.vec3(ex, "camera_t_in_ldv_m", "extrinsics.");
  e.ptu_r0 = rd.rotation(ex, "ptu_r0", "extrinsics.");
  e.ptu_t_in_ldv_m = rd.vec3(ex, "ptu_t_in_ldv_m", "extrinsics.");
  e.mirror_normal_in_ptu = rd.vec3(ex, "mirror_normal_in_ptu", "extrinsics.");
  e.mirror_offset_in_ptu_m = rd.number(ex, "mirror_offset_in_ptu_m", "extrinsics.");
  if (rd.failed()) return rd.status();
  if (std::abs(e.mirror_normal_in_ptu.norm() - 1.0) > 1e-6) {
    rd.fail("extrinsics.mirror_normal_in_ptu", "must be a unit vector");
    return rd.status();
  }

  const cv::FileNode in = root["intrinsics"];
  if (in.empty() || !in.isSeq() || in.size() == 0) {
    rd.fail("intrinsics", in.empty() ? "is missing" : "must be a non-empty sequence");
    return rd.status();
  }
  std::vector<geom::ZoomIntrinsics> entries;
  for (int i = 0; i < static_cast<int>(in.size()); ++i) {
    const cv::FileNode z = in[i];
    const std::string where = "intrinsics[" + std::to_string(i) + "].";
    if (!z.isMap()) {
      rd.fail(where.substr(0, where.size() - 1), "must be a map");
      return rd.status();
    }
    geom::ZoomIntrinsics zi;
    zi.zoom_position = rd.integer(z, "zoom_position", where);
    zi.intrinsics.fx_px = rd.number(z, "fx_px", where);
    zi.intrinsics.fy_px = rd.number(z, "fy_px", where);
    zi.intrinsics.cx_px = rd.number(z, "cx_px", where);
    zi.intrinsics.cy_px = rd.number(z, "cy_px", where);
    zi.intrinsics.k1 = rd.number(z, "k1", where);
    zi.intrinsics.k2 = rd.number(z, "k2", where);
    zi.intrinsics.width_px = rd.integer(z, "width_px", where);
    zi.intrinsics.height_px = rd.integer(z, "height_px", where);
    zi.reprojection_rms_px = rd.number(z, "reprojection_rms_px", where);
    if (rd.failed()) return rd.status();
    if (!(zi.intrinsics.fx_px > 0.0) || !(zi.intrinsics.fy_px > 0.0)) {
      rd.fail(where + "fx_px", "and fy_px must be positive");
      return rd.status();
    }
    if (zi.intrinsics.width_px <= 0 || zi.intrinsics.height_px <= 0) {
      rd.fail(where + "width_px", "and height_px must be positive");
      return rd.status();
    }
    for (const auto& prev : entries) {
      if (prev.zoom_position == zi.zoom_position) {
        rd.fail(where + "zoom_position",
                "repeats zoom " + std::to_string(zi.zoom_position) + " (must be unique)");
        return rd.status();
      }
      if (prev.intrinsics.width_px != zi.intrinsics.width_px ||
          prev.intrinsics.height_px != zi.intrinsics.height_px) {
        rd.fail(where + "width_px", "differs from an earlier entry's image size");
        return rd.status();
      }
    }
    entries.push_back(zi);
  }
  c.intrinsics = geom::ZoomIntrinsicsTable(entries);

  const cv::FileNode fo = root["focus"];
  if (fo.empty() || !fo.isMap()) {
    rd.fail("focus", fo.empty() ? "is missing" : "must be a map");
    return rd.status();
  }
  c.focus.a = rd.number(fo, "a_per_step", "focus.");
  c.focus.b = rd.number(fo, "b_ln_m", "focus.");
  c.focus.lens_focal_m = rd.number(fo, "lens_focal_m", "focus.");
  c.focus.min_step = rd.integer(fo, "min_step", "focus.");
  c.focus.max_step = rd.integer(fo, "max_step", "focus.");
  if (rd.failed()) return rd.status();
  if (c.focus.a == 0.0) rd.fail("focus.a_per_step", "must be non-zero");
  if (!(c.focus.lens_focal_m > 0.0)) rd.fail("focus.lens_focal_m", "must be positive");
  if (c.focus.min_step >= c.focus.max_step) rd.fail("focus.min_step", "must be below max_step");
  if (rd.failed()) return rd.status();

  const cv::FileNode em = root["error_model"];
  if (em.empty() || !em.isMap()) {
    rd.fail("error_model", em.empty() ? "is missing" : "must be a map");
    return rd.status();
  }
  c.spot_pixel_error_px = rd.number(em, "spot_pixel_error_px", "error_model.");
  c.ptu_resolution_rad = rd.number(em, "ptu_resolution_rad", "error_model.");
  if (rd.failed()) return rd.status();
  if (c.spot_pixel_error_px < 0.0 || c.ptu_resolution_rad < 0.0) {
    rd.fail("error_model", "values must be non-negative");
    return rd.status();
  }
  if (meta) *meta = m;
  return c;
}
}  // namespace

// OpenCV's parser throws on some malformed input beyond what the Reader checks (a string of
// impossible length threw std::length_error: fuzz_calibration_file): any exception is the file's
// fault and becomes an error naming it.
Result<geom::RigCalibration> load_calibration(const std::string& path, CalibrationMetadata* meta) {
  try {
    return load_unguarded(path, meta);
  } catch (const cv::Exception& ex) {
    return Status(StatusCode::invalid_argument,
                  "calibration file '" + path + "' could not be read: " + ex.err);
  } catch (const std::exception& ex) {
    return Status(StatusCode::invalid_argument,
                  "calibration file '" + path + "' could not be read: " + ex.what());
  }
}

Status check_calibration_matches(const geom::RigCalibration& c, const CalibrationMetadata& meta,
                                 const DeviceExpectations& dev) {
  auto mismatch = [](const std::string& what) {
    return Status(StatusCode::invalid_argument, "calibration does not match the devices: " + what);
  };
  auto name_check = [&](const std::optional<std::string>& want, const std::string& have,
                        const char* which) -> std::optional<Status> {
    if (want && !have.empty() && *want != have) {
      return mismatch(std::string(which) + " is '" + *want +
                      "' but the calibration was made with '" + have + "'");
    }
    return std::nullopt;
  };
  if (auto s = name_check(dev.camera_name, meta.camera_name, "camera")) return *s;
  if (auto s = name_check(dev.ptu_name, meta.ptu_name, "PTU")) return *s;
  if (auto s = name_check(dev.ldv_name, meta.ldv_name, "vibrometer")) return *s;
  if (c.intrinsics.empty()) return mismatch("the calibration has no intrinsics");
  const geom::Intrinsics& k = c.intrinsics.entries().front().intrinsics;
  if ((dev.image_width_px && *dev.image_width_px != k.width_px) ||
      (dev.image_height_px && *dev.image_height_px != k.height_px)) {
    return mismatch("camera image is " + std::to_string(dev.image_width_px.value_or(k.width_px)) +
                    "x" + std::to_string(dev.image_height_px.value_or(k.height_px)) +
                    " px, calibration is " + std::to_string(k.width_px) + "x" +
                    std::to_string(k.height_px) + " px");
  }
  if ((dev.focus_min_step && *dev.focus_min_step != c.focus.min_step) ||
      (dev.focus_max_step && *dev.focus_max_step != c.focus.max_step)) {
    return mismatch("vibrometer focus range is " +
                    std::to_string(dev.focus_min_step.value_or(c.focus.min_step)) + ".." +
                    std::to_string(dev.focus_max_step.value_or(c.focus.max_step)) +
                    ", calibration has " + std::to_string(c.focus.min_step) + ".." +
                    std::to_string(c.focus.max_step));
  }
  return {};
}

}  // namespace ldv::calib
