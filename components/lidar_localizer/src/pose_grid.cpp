#include "milepost/lidar_localizer/pose_grid.hpp"

#include <cmath>
#include <stdexcept>

namespace milepost::lidar_localizer {

PoseGrid::PoseGrid(const PoseGridConfig& config, const Eigen::Vector2d& center, double heading)
    : config_(config), center_(center), heading_(heading) {
  if (config.longitudinal_steps < 1 || config.lateral_steps < 1 || config.yaw_steps < 1) {
    throw std::invalid_argument("PoseGrid: every step count must be at least 1");
  }
  if (!(config.longitudinal_range_m >= 0.0) || !(config.lateral_range_m >= 0.0) || !(config.yaw_range_deg >= 0.0)) {
    throw std::invalid_argument("PoseGrid: ranges must be non-negative");
  }
  forward_ = {std::cos(heading), std::sin(heading)};
  left_ = {-forward_.y(), forward_.x()};
  auto step = [](double range, int n) { return n > 1 ? 2.0 * range / (n - 1) : 0.0; };
  lon_step_ = step(config.longitudinal_range_m, config.longitudinal_steps);
  lat_step_ = step(config.lateral_range_m, config.lateral_steps);
  yaw_step_ = step(config.yaw_range_deg * M_PI / 180.0, config.yaw_steps);
  lon_origin_ = 0.5 * (config.longitudinal_steps - 1);
  lat_origin_ = 0.5 * (config.lateral_steps - 1);
  yaw_origin_ = 0.5 * (config.yaw_steps - 1);
}

PoseGrid PoseGrid::span(int axis, int first, int count) const {
  if (count < 1 || steps(axis) < 2) throw std::invalid_argument("PoseGrid::span: an axis of several hypotheses and count >= 1");
  PoseGrid g = *this;
  int* counts[3] = {&g.config_.longitudinal_steps, &g.config_.lateral_steps, &g.config_.yaw_steps};
  double* origin[3] = {&g.lon_origin_, &g.lat_origin_, &g.yaw_origin_};
  const double step[3] = {lon_step_, lat_step_, yaw_step_};
  *counts[axis] = count;
  *origin[axis] -= first;
  const double half = 0.5 * (count - 1) * step[axis];
  if (axis == 0) g.config_.longitudinal_range_m = half;
  if (axis == 1) g.config_.lateral_range_m = half;
  if (axis == 2) g.config_.yaw_range_deg = half * 180.0 / M_PI;
  return g;
}

}  // namespace milepost::lidar_localizer
