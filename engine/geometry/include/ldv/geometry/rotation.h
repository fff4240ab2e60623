#pragma once
// Rotation conventions shared by the PTZ camera and the PTU (NOTES section 1).
//
// Every pan/tilt head here composes as  R = R0 * R_pan(pan) * R_tilt(tilt):
//   R_pan(a)  = rotation about the head's +Y axis by a   (+a turns +Z towards +X: "right" for a
//   camera) R_tilt(b) = rotation about the head's +X axis by b   (+b turns +Z towards -Y: "up" for
//   a camera
//                                                          whose +Y points down, as in OpenCV)
// Angles are radians. Templates so that Ceres' Jets can run the same model in calibration.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace ldv::geom {

template <typename T>
Eigen::Matrix<T, 3, 3> rot_pan(const T& pan_rad) {
  using std::cos;
  using std::sin;
  const T c = cos(pan_rad), s = sin(pan_rad);
  Eigen::Matrix<T, 3, 3> r;
  r << c, T(0), s, T(0), T(1), T(0), -s, T(0), c;
  return r;
}

template <typename T>
Eigen::Matrix<T, 3, 3> rot_tilt(const T& tilt_rad) {
  using std::cos;
  using std::sin;
  const T c = cos(tilt_rad), s = sin(tilt_rad);
  Eigen::Matrix<T, 3, 3> r;
  r << T(1), T(0), T(0), T(0), c, -s, T(0), s, c;
  return r;
}

// R0 * R_pan(pan) * R_tilt(tilt): the head's orientation for the given angles.
template <typename T>
Eigen::Matrix<T, 3, 3> pan_tilt_rotation(const Eigen::Matrix<T, 3, 3>& r0, const T& pan_rad,
                                         const T& tilt_rad) {
  return r0 * rot_pan(pan_rad) * rot_tilt(tilt_rad);
}

// Rotation from an axis-angle vector (direction = axis, norm = angle in rad); works on Jets.
template <typename T>
Eigen::Matrix<T, 3, 3> rotation_from_axis_angle(const Eigen::Matrix<T, 3, 1>& w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = w.squaredNorm();
  Eigen::Matrix<T, 3, 3> k;
  k << T(0), -w.z(), w.y(), w.z(), T(0), -w.x(), -w.y(), w.x(), T(0);
  if (theta2 > T(1e-16)) {
    const T theta = sqrt(theta2);
    return Eigen::Matrix<T, 3, 3>::Identity() + (sin(theta) / theta) * k +
           ((T(1) - cos(theta)) / theta2) * k * k;
  }
  return Eigen::Matrix<T, 3, 3>::Identity() + k + T(0.5) * k * k;
}

inline Eigen::Vector3d axis_angle_from_rotation(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

// A rigid transform named by the frames it maps: b_from_a * x_in_a = x_in_b.
struct Rigid3 {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return rotation * x + translation; }
  Rigid3 operator*(const Rigid3& o) const {
    return {rotation * o.rotation, rotation * o.translation + translation};
  }
  Rigid3 inverse() const { return {rotation.transpose(), -(rotation.transpose() * translation)}; }
};

constexpr double kPi = 3.14159265358979323846;
constexpr double deg_to_rad(double deg) {
  return deg * kPi / 180.0;
}
constexpr double rad_to_deg(double rad) {
  return rad * 180.0 / kPi;
}

}  // namespace ldv::geom
