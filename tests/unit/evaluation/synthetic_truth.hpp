#pragma once
// Synthetic drives for the evaluation tests, at UTM-scale coordinates (zone 14N, millions of
// metres north) so precision losses show: a straight road at a fixed heading or a circular arc,
// driven at constant speed, and estimates displaced by known body-frame offsets.
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "milepost/evaluation/estimate.hpp"
#include "milepost/evaluation/truth.hpp"

namespace milepost::evaluation::test {

inline constexpr TimeNs kT0 = 1700000000000000000LL;

struct Road {
  double east = 612345.25;    // m, start
  double north = 3456789.75;  // m
  double up = 231.5;
  double heading = 0.5236;    // rad, counter-clockwise from east
  double speed = 25.0;        // m/s
  double radius = 0.0;        // m, 0: straight; > 0 turns left
  double yaw_rate_extra = 0.0;  // rad/s added to the heading only (a crabbing body), for slerp tests

  Eigen::Vector3d position(double t) const {
    if (radius <= 0.0) {
      return {east + speed * t * std::cos(heading), north + speed * t * std::sin(heading), up};
    }
    const double a = speed * t / radius;
    // Centre to the left of the start heading.
    const double cx = east - radius * std::sin(heading);
    const double cy = north + radius * std::cos(heading);
    return {cx + radius * std::sin(heading + a), cy - radius * std::cos(heading + a), up};
  }
  double yaw(double t) const {
    return heading + (radius > 0.0 ? speed * t / radius : 0.0) + yaw_rate_extra * t;
  }
  TruthSample sample(double t) const {
    TruthSample s;
    s.stamp = kT0 + from_seconds(t);
    s.position = position(t);
    s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw(t), Eigen::Vector3d::UnitZ()));
    s.odometer = speed * t;
    return s;
  }
  std::vector<TruthSample> samples(double duration_s, double rate_hz = 100.0) const {
    std::vector<TruthSample> out;
    const int n = static_cast<int>(std::lround(duration_s * rate_hz));
    for (int i = 0; i <= n; ++i) out.push_back(sample(i / rate_hz));
    return out;
  }
};

// The estimate at the truth pose moved by (longitudinal, lateral) in the truth's body frame and
// turned by yaw.
inline EstimateSample offset_estimate(const TruthSample& truth, double longitudinal, double lateral,
                                      double yaw = 0.0, double vertical = 0.0) {
  EstimateSample e;
  e.stamp = truth.stamp;
  e.position = truth.position + truth.orientation * Eigen::Vector3d(longitudinal, lateral, vertical);
  e.orientation = truth.orientation * Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return e;
}

}  // namespace milepost::evaluation::test
