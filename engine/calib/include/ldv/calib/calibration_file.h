#pragma once
// The calibration file: geom::RigCalibration as OpenCV FileStorage YAML, versioned, with units in
// the key names. Loading checks everything it reads (types, finiteness, orthonormal rotations,
// unit normals, sorted unique zooms, a usable focus law) and names the key and the file on error.
#include <optional>
#include <string>

#include "ldv/devices/status.h"
#include "ldv/geometry/rig_calibration.h"

namespace ldv::calib {

inline constexpr const char* kCalibrationFormat = "ldv_rig_calibration";
inline constexpr int kCalibrationFormatVersion = 1;

// Who the calibration belongs to (written alongside; checked by check_calibration_matches).
struct CalibrationMetadata {
  std::string camera_name, ptu_name, ldv_name;
  std::string created_utc;  // ISO 8601, informational
  std::string notes;        // e.g. residuals and uncertainties of the solve
};

Status save_calibration(const std::string& path, const geom::RigCalibration& calibration,
                        const CalibrationMetadata& metadata = {});

Result<geom::RigCalibration> load_calibration(const std::string& path,
                                              CalibrationMetadata* metadata = nullptr);

// What the connected devices report; unset fields are not checked.
struct DeviceExpectations {
  std::optional<std::string> camera_name, ptu_name, ldv_name;
  std::optional<int> image_width_px, image_height_px;
  std::optional<int> focus_min_step, focus_max_step;
};

// invalid_argument naming the first mismatch (e.g. a calibration made at another image size).
Status check_calibration_matches(const geom::RigCalibration& calibration,
                                 const CalibrationMetadata& metadata,
                                 const DeviceExpectations& devices);

}  // namespace ldv::calib
