#pragma once
// Angle helpers every estimator shares.
#include <cmath>

namespace milepost {

// An angle (rad) wrapped to [-pi, pi].
inline double wrap_angle(double a) { return std::remainder(a, 2.0 * M_PI); }

}  // namespace milepost
