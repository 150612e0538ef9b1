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
}

}  // namespace milepost::lidar_localizer
