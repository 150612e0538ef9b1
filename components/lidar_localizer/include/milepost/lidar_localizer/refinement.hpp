#pragma once
// Final refinement (after DESIGN.md section 4, step 5): the pose sampling knows the pose to its
// grid's step (10.5 cm, 5.3 cm, 0.05 deg at the paper's grid), and a sharp posterior's estimate
// is a compromise of its nearest hypotheses. Below the step the NDT cost the sampling scored is
// smooth between the points' voxel changes: Gauss-Newton over x, y and yaw (z, roll and pitch
// optionally) from the chosen estimate, holding each iteration's association (voxel and inlier
// of every point) as ICP does, descends that same bounded cost (points past the bound or in an
// empty voxel cost a constant), and the lowest pose it visits is the answer.
//
// In the fused mode the intensity likelihood joins as the Gaussian of its distribution over the
// grid (a lookup of 12.5 cm cells, snapped to the hypotheses' lattice: nothing to differentiate),
// so the objective is the fused posterior's negative log: the NDT cost over its temperature plus
// that Gaussian's exponent. Axes on which the fused distribution is flat are held at the sampling's
// estimate (nothing there to refine), and a refined pose that leaves the peak's neighbourhood or
// the grid is discarded: the refinement resolves the peak, it does not move to another one.
#include "milepost/lidar_localizer/initial_optimization.hpp"
#include "milepost/lidar_localizer/local_map.hpp"
#include "milepost/lidar_localizer/pose_scoring.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace milepost::lidar_localizer {

struct RefinementConfig {
  bool enabled = true;
  uint32_t points = 2000;   // NDT points used, an even stride over the NDT sample (0: all)
  int max_iterations = 10;
  int line_search_doublings = 6;  // each step is stretched up to 2^this while the objective falls
  // The refined translation and yaw must stay within the peak's neighbourhood: this many of its
  // spreads, and at least min_shift_steps grid steps, from the sampling's estimate on every axis;
  // else the sampling's estimate stands.
  double max_shift_sigmas = 2.0;
  double min_shift_steps = 3.0;

  template <typename S>
  static void describe(S& s) {
    using C = RefinementConfig;
    s.field("enabled", &C::enabled, "refine the sampled pose below the grid step on the NDT cost");
    s.field("points", &C::points, "NDT points in the refinement (0: the whole NDT sample)").range(0u, 1000000u);
    s.field("max_iterations", &C::max_iterations, "Gauss-Newton iterations at most").range(1, 100);
    s.field("line_search_doublings", &C::line_search_doublings,
            "a step is doubled up to this many times while the objective falls").range(0, 20);
    s.field("max_shift_sigmas", &C::max_shift_sigmas,
            "largest accepted move from the sampled estimate, in the peak's spreads (at least a grid step)")
        .range(0.1, 100.0);
    s.field("min_shift_steps", &C::min_shift_steps, "largest accepted move is at least this many grid steps")
        .range(0.0, 100.0);
  }
};

// What the refinement optimizes, around `start`: offsets (longitudinal, lateral) along `heading`'s
// axes, the yaw offset, and z, roll, pitch.
struct RefinementProblem {
  LocalPose start;
  double heading = 0.0;                 // the axes of the translation offsets
  std::array<bool, 3> free{true, true, true};  // longitudinal, lateral, yaw; held at 0 where false
  bool free_attitude = false;           // z, roll and pitch too (else held at the start's)
  double ndt_temperature = 1.0;         // the NDT cost is divided by this
  // The Gaussian the intensity likelihood adds over (longitudinal, lateral, yaw) offsets from
  // `start`: mean and information (zero: none).
  Eigen::Vector3d intensity_mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d intensity_information = Eigen::Matrix3d::Zero();
};

struct RefinementResult {
  LocalPose pose;                      // the refined pose (start where nothing changed)
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // (lon, lat, yaw) of pose from start
  int iterations = 0;
  double initial_objective = 0.0, final_objective = 0.0;
  uint32_t points = 0;
  bool converged = false;
};

// The objective at a pose: the bounded NDT cost of `points` over the temperature plus the
// intensity Gaussian's exponent (half its Mahalanobis distance): the function refine_pose descends.
double refinement_objective(const LocalMap& map, const RefinementProblem& problem, const BodyPoints& points,
                            const ScoringConfig& scoring, const LocalPose& pose);

RefinementResult refine_pose(const LocalMap& map, const RefinementProblem& problem, const BodyPoints& ndt_points,
                             const ScoringConfig& scoring, const RefinementConfig& config);

}  // namespace milepost::lidar_localizer
