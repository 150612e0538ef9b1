#pragma once
// The ESKF's recent states, so each scan gets its prior at its own scan time: the localizer
// starts on a scan after its sweep ended, by when the ESKF has moved on.
#include "milepost/common/time.hpp"
#include "milepost/lidar_localizer/localizer.hpp"

#include <milepost/msg/types.hpp>

#include <Eigen/Geometry>

#include <deque>
#include <mutex>

namespace milepost::lidar_localizer {

struct StateSample {
  TimeNs t = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d velocity_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_body = Eigen::Vector3d::Zero();
  double position_std_m = 0.0;  // horizontal, from the source's covariance (0: unknown)
  double yaw_std_rad = 0.0;
  // The horizontal position std along the body's x and y axes at the sample's heading (0: unknown).
  double longitudinal_std_m = 0.0;
  double lateral_std_m = 0.0;
};

// The ESKF's published state (its position and yaw std from the 9 x 9 error covariance), and a
// ground-truth sample (no uncertainty), as prior samples.
StateSample state_from_pva(const msg::Pva& pva);
StateSample state_from_truth(const msg::GroundTruth& truth);

class PriorHistory {
 public:
  explicit PriorHistory(double keep_s = 2.0) : keep_ns_(static_cast<TimeNs>(keep_s * 1e9)) {}
  // Samples must come in stamp order; an older or equal stamp is rejected (returns false).
  bool add(const StateSample& s);
  // The state at t: interpolated between the samples around it, or extrapolated with the newest
  // sample's velocity when t is at most max_extrapolation_s past it. False otherwise.
  // The prior's position and yaw std are those of the sample at or after t (the newest when
  // extrapolating).
  bool at(TimeNs t, double max_extrapolation_s, Prior* out) const;
  TimeNs newest() const;

 private:
  TimeNs keep_ns_;
  mutable std::mutex mutex_;
  std::deque<StateSample> samples_;
};

}  // namespace milepost::lidar_localizer
