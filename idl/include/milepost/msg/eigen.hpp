#pragma once
// The IDL's vectors and quaternions as Eigen's and back (header-only: the user brings Eigen).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <milepost/msg/Common.h>

namespace milepost::msg {

inline Eigen::Vector3d to_eigen(const Vector3& v) { return {v.x(), v.y(), v.z()}; }
inline Eigen::Quaterniond to_eigen(const Quaternion& q) { return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()); }

inline Vector3 from_eigen(const Eigen::Vector3d& v) {
  Vector3 m;
  m.x(v.x());
  m.y(v.y());
  m.z(v.z());
  return m;
}

inline Quaternion from_eigen(const Eigen::Quaterniond& q) {
  Quaternion m;
  m.w(q.w());
  m.x(q.x());
  m.y(q.y());
  m.z(q.z());
  return m;
}

}  // namespace milepost::msg
