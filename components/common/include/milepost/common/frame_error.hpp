#pragma once
// The error of one pose estimate against the truth, with the paper's conventions (DESIGN.md
// section 3), and the statistics of an axis' errors over a drive: the one definition behind the
// evaluation of a run (milepost-eval, the benchmark) and the localizer's drive evaluation (tests,
// milepost-localize --drive).
//   e = R_gt^T (p_est - p_gt): e.x longitudinal, e.y lateral, e.z vertical;
//   yaw error = wrap(yaw_est - yaw_gt);
//   a frame fails when |lateral| > 0.20 m, |longitudinal| > 0.50 m or |yaw| > 0.30 deg.
#include <cstdint>

#include <Eigen/Geometry>

#include "milepost/common/config.hpp"

namespace milepost {

struct Thresholds {
  double lateral_m = 0.20;
  double longitudinal_m = 0.50;
  double yaw_deg = 0.30;

  static void describe(config::Schema<Thresholds>& s);
};

// Heading of the body x axis, counter-clockwise from the world's x (east).
double yaw_of(const Eigen::Quaterniond& q);

struct PoseError {
  double longitudinal_m = 0.0;
  double lateral_m = 0.0;
  double vertical_m = 0.0;
  double yaw_rad = 0.0;
  bool fails_lateral = false;
  bool fails_longitudinal = false;
  bool fails_yaw = false;

  bool fails() const { return fails_lateral || fails_longitudinal || fails_yaw; }
  // Integrity: the reported 3-sigma (standard deviations along the truth's body axes) covers the
  // error on every axis over its threshold.
  bool covered(double sigma_longitudinal_m, double sigma_lateral_m, double sigma_yaw_rad) const;
};

PoseError pose_error(const Eigen::Vector3d& truth_position, const Eigen::Quaterniond& truth_orientation,
                     const Eigen::Vector3d& position, double yaw, const Thresholds& thresholds);

// One axis' errors over a drive: RMSE, mean, largest magnitude, frames over its threshold.
struct ErrorStats {
  uint64_t frames = 0;
  uint64_t failed = 0;
  double sum = 0.0;
  double sum_squares = 0.0;
  double max_abs = 0.0;

  void add(double error, bool fails = false);
  double rmse() const;
  double mean() const;
};

}  // namespace milepost
