#pragma once
// The road reference line (the median's center line) sampled every 0.5 m, and the driving
// direction's lanes on its right. Positions are kept relative to the UTM origin so the sampled
// geometry keeps millimetre precision; the public interface returns world (UTM) coordinates.
#include <string>
#include <vector>

#include "milepost/sim/scenario.hpp"
#include "milepost/sim/types.hpp"

namespace milepost::sim {

// The ground-plane path of a KITTI pose file (forward, left), and its curvature resampled every
// `step` metres of arc length (heading smoothed over +-5 m). Throws naming the file and line.
std::vector<Eigen::Vector2d> read_kitti_path(const std::string& path);
std::vector<double> path_curvature(const std::vector<Eigen::Vector2d>& points, double step);

class RoadLine : public LanePath {
 public:
  // Margin of road kept before s = 0 and after the clip end, so sensors see road there too.
  static constexpr double kMargin = 250.0;
  static constexpr double kStep = 0.5;

  RoadLine(const RoadSpec& spec, double length_m);

  double length() const override { return length_; }
  RoadFrame frame_at(double s, double lateral) const override;
  double lane_center(int lane) const override;
  int lane_count() const override { return lanes_; }
  RoadCoord project(double x, double y) const override;

  // Local (origin-relative) variants used by the world's raster and raycaster.
  Eigen::Vector2d local_point(double s, double d) const;
  double z_at(double s, double d) const;
  // Newton refinement from a hint s; returns (s, d) of local point (x, y).
  RoadCoord project_local(double x, double y, double s_hint) const;
  RoadCoord project_local(double x, double y) const;
  double s_min() const { return -kMargin; }
  double s_max() const { return length_ + kMargin; }
  const Eigen::Vector3d& origin() const { return origin_; }
  double curvature(double s) const;
  double heading(double s) const;

 private:
  struct Sample {
    double x, y, heading, curvature;
    double bank = 0.0;  // superelevation, rad, run off smoothly over curvature changes
    double tan_bank = 0.0;
    double cos_h = 1.0, sin_h = 0.0;
  };
  void sample_at(double s, double& x, double& y, double& heading, double& curvature) const;
  // The same with the heading's cosine and sine (no trigonometric calls on the hot path).
  void sample_at(double s, double& x, double& y, double& heading, double& curvature, double& c, double& sn) const;
  double grade(double s) const;
  double superelevation(double s) const;
  size_t nearest_sample(double x, double y) const;

  RoadSpec spec_;
  double length_;
  int lanes_;
  Eigen::Vector3d origin_;
  std::vector<Sample> samples_;  // s = s_min() + i * kStep
  // Grid index over the samples for the initial guess of project().
  double grid_x0_ = 0, grid_y0_ = 0, grid_cell_ = 25.0;
  int grid_nx_ = 0, grid_ny_ = 0;
  std::vector<std::vector<uint32_t>> grid_;
};

}  // namespace milepost::sim
