#pragma once
// The ground-truth trajectory of a drive (/ground_truth/pose), looked up at arbitrary stamps:
// position interpolated linearly, attitude by slerp, the odometer linearly.
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "milepost/common/time.hpp"

namespace milepost::evaluation {

struct TruthSample {
  TimeNs stamp = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // base_link in UTM ENU, m
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body to world
  double odometer = 0.0;  // m driven since the start of the drive
};

// Where a stamp falls relative to the truth.
enum class TruthCoverage {
  Inside,   // between two samples no further apart than the allowed gap
  Outside,  // before the first or after the last sample
  Gap,      // between two samples further apart than the allowed gap
};

struct TruthLookup {
  TruthCoverage coverage = TruthCoverage::Outside;
  TruthSample sample;  // valid when coverage == Inside
};

class TruthTrajectory {
 public:
  // Sorts by stamp. Samples with a stamp already seen, a non-finite value or a zero quaternion
  // are dropped and counted (rejected()). max_gap: two neighbours further apart than this are
  // not interpolated between.
  explicit TruthTrajectory(std::vector<TruthSample> samples, TimeNs max_gap = from_seconds(0.5));

  TruthLookup at(TimeNs stamp) const;

  bool empty() const { return samples_.empty(); }
  TimeNs start() const;
  TimeNs end() const;
  const std::vector<TruthSample>& samples() const { return samples_; }
  uint64_t rejected() const { return rejected_; }

 private:
  std::vector<TruthSample> samples_;
  TimeNs max_gap_;
  uint64_t rejected_ = 0;
};

}  // namespace milepost::evaluation
