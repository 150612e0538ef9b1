#pragma once
// Helpers shared by the ESKF's translation units (eskf.cpp, start.cpp).
#include <Eigen/Core>
#include <cmath>

#include <milepost/msg/types.hpp>

namespace milepost::eskf::detail {

constexpr double kDeg = M_PI / 180.0;

inline Eigen::Vector3d vec(const msg::Vector3& v) { return {v.x(), v.y(), v.z()}; }
inline bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace milepost::eskf::detail
