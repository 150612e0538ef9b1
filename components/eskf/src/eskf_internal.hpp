#pragma once
// Helpers shared by the ESKF's translation units (eskf.cpp, start.cpp).
#include <Eigen/Core>
#include <cmath>

namespace milepost::eskf::detail {

constexpr double kDeg = M_PI / 180.0;

inline bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace milepost::eskf::detail
