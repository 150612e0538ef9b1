#pragma once
// Initial optimization (DESIGN.md section 4, step 1): Levenberg-Marquardt (Ceres) over z, roll and
// pitch, minimizing the NDT Mahalanobis cost of a point sample, x, y and yaw held at the prior.
#include "milepost/lidar_localizer/local_map.hpp"
#include "milepost/lidar_localizer/pose_scoring.hpp"

#include <Eigen/Core>

#include <cstdint>

namespace milepost::lidar_localizer {

struct InitialOptimizationConfig {
  uint32_t points = 1500;        // NDT points used, an even stride over the NDT sample
  double max_range_m = 1000.0;   // horizontal range of the points used
  // Past about five iterations the LM mostly moves points between voxels and back: with 10, half
  // the scans of the paper rig ran out of iterations, and the errors over four simulated clips
  // were the same as with 5.
  int max_iterations = 5;
  double loss_scale = 2.0;       // Cauchy loss scale on the Mahalanobis residual (robust to changed places)
  double covariance_scale = 4.0; // the Gauss-Newton covariance underrates the error of correlated points

  template <typename S>
  static void describe(S& s) {
    using C = InitialOptimizationConfig;
    s.field("points", &C::points, "NDT points in the optimization").range(10u, 100000u);
    s.field("max_range_m", &C::max_range_m, "farthest point in the optimization (horizontal), m").range(1.0, 1000.0);
    s.field("max_iterations", &C::max_iterations, "Levenberg-Marquardt iterations at most").range(1, 100);
    s.field("loss_scale", &C::loss_scale, "Cauchy loss scale").range(0.01, 100.0);
    s.field("covariance_scale", &C::covariance_scale, "inflation of the z/roll/pitch covariance").range(0.01, 1e4);
  }
};

// A planar pose in the local map frame with height and attitude.
struct LocalPose {
  double x = 0.0, y = 0.0, z = 0.0;
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
};

struct InitialOptimizationResult {
  Attitude attitude;                 // optimized z, roll, pitch
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // of (z, roll, pitch)
  int iterations = 0;
  uint32_t matched_points = 0;       // points in an occupied voxel at the solution
  double initial_cost = 0.0;
  double final_cost = 0.0;
  bool converged = false;
};

InitialOptimizationResult optimize_height_attitude(const LocalMap& map, const LocalPose& prior, const BodyPoints& points,
                                                   const InitialOptimizationConfig& config);

}  // namespace milepost::lidar_localizer
