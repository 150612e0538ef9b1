#pragma once
// The elementary rotations of a LocalPose's attitude, R = Rz(yaw) Ry(pitch) Rx(roll), and their
// derivatives by their angle: what the initial optimization and the refinement differentiate.
#include <Eigen/Core>

#include <cmath>

namespace milepost::lidar_localizer::euler {

inline Eigen::Matrix3d rz(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return (Eigen::Matrix3d() << c, -s, 0, s, c, 0, 0, 0, 1).finished();
}
inline Eigen::Matrix3d drz(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return (Eigen::Matrix3d() << -s, -c, 0, c, -s, 0, 0, 0, 0).finished();
}
inline Eigen::Matrix3d ry(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return (Eigen::Matrix3d() << c, 0, s, 0, 1, 0, -s, 0, c).finished();
}
inline Eigen::Matrix3d dry(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return (Eigen::Matrix3d() << -s, 0, c, 0, 0, 0, -c, 0, -s).finished();
}
inline Eigen::Matrix3d rx(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return (Eigen::Matrix3d() << 1, 0, 0, 0, c, -s, 0, s, c).finished();
}
inline Eigen::Matrix3d drx(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return (Eigen::Matrix3d() << 0, 0, 0, 0, -s, -c, 0, c, -s).finished();
}

}  // namespace milepost::lidar_localizer::euler
