#pragma once
// SO(3) exponential and logarithm maps and their right Jacobians (Sola, "A micro Lie theory for
// state estimation in robotics", 2018, eqs. 143-146). Small angles use the Taylor series, so
// every function is exact to double precision near zero.
#include "milepost/common/angles.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace milepost::eskf::so3 {

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

inline Eigen::Matrix3d exp(const Eigen::Vector3d& theta) {
  const double a2 = theta.squaredNorm();
  const Eigen::Matrix3d k = skew(theta);
  if (a2 < 1e-12) return Eigen::Matrix3d::Identity() + k + 0.5 * k * k;
  const double a = std::sqrt(a2);
  return Eigen::Matrix3d::Identity() + (std::sin(a) / a) * k + ((1.0 - std::cos(a)) / a2) * k * k;
}

inline Eigen::Vector3d log(const Eigen::Matrix3d& r) {
  // Through the quaternion: stable at every angle, including near pi.
  Eigen::Quaterniond q(r);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return (2.0 * std::atan2(s, q.w()) / s) * q.vec();
}

// Jr(theta): Exp(theta + d) ~= Exp(theta) Exp(Jr(theta) d).
inline Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& theta) {
  const double a2 = theta.squaredNorm();
  const Eigen::Matrix3d k = skew(theta);
  if (a2 < 1e-10) return Eigen::Matrix3d::Identity() - 0.5 * k + k * k / 6.0;
  const double a = std::sqrt(a2);
  return Eigen::Matrix3d::Identity() - ((1.0 - std::cos(a)) / a2) * k + ((a - std::sin(a)) / (a2 * a)) * k * k;
}

// Jr^-1(theta): Log(Exp(theta) Exp(d)) ~= theta + Jr^-1(theta) d.
inline Eigen::Matrix3d right_jacobian_inverse(const Eigen::Vector3d& theta) {
  const double a2 = theta.squaredNorm();
  const Eigen::Matrix3d k = skew(theta);
  if (a2 < 1e-10) return Eigen::Matrix3d::Identity() + 0.5 * k + k * k / 12.0;
  const double a = std::sqrt(a2);
  return Eigen::Matrix3d::Identity() + 0.5 * k +
         (1.0 / a2 - (1.0 + std::cos(a)) / (2.0 * a * std::sin(a))) * k * k;
}

// Yaw of a body-to-world rotation (heading counter-clockwise from east, the body x axis).
inline double yaw_of(const Eigen::Matrix3d& r) { return std::atan2(r(1, 0), r(0, 0)); }

using milepost::wrap_angle;

}  // namespace milepost::eskf::so3
