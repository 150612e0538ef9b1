#pragma once
// Angle helpers every estimator shares.
#include <cmath>

namespace milepost {

// An angle (rad) wrapped to (-pi, pi].
inline double wrap_angle(double a) {
  const double w = std::remainder(a, 2.0 * M_PI);  // [-pi, pi]
  return w <= -M_PI ? w + 2.0 * M_PI : w;
}

}  // namespace milepost
