#include "milepost/common/frame_error.hpp"

#include <algorithm>
#include <cmath>

#include "milepost/common/angles.hpp"

namespace milepost {
namespace {

double yaw_of_rotation(const Eigen::Matrix3d& r) { return std::atan2(r(1, 0), r(0, 0)); }

}  // namespace

void Thresholds::describe(config::Schema<Thresholds>& s) {
  s.field("lateral_m", &Thresholds::lateral_m, "a frame fails when |lateral error| exceeds this, m").range(1e-6, 100.0);
  s.field("longitudinal_m", &Thresholds::longitudinal_m, "a frame fails when |longitudinal error| exceeds this, m")
      .range(1e-6, 100.0);
  s.field("yaw_deg", &Thresholds::yaw_deg, "a frame fails when |yaw error| exceeds this, deg").range(1e-6, 180.0);
}

double yaw_of(const Eigen::Quaterniond& q) {
  return yaw_of_rotation(q.normalized().toRotationMatrix());
}

bool PoseError::covered(double sigma_longitudinal_m, double sigma_lateral_m, double sigma_yaw_rad) const {
  auto covers = [](bool fails_axis, double error, double sigma) { return !fails_axis || std::fabs(error) <= 3.0 * sigma; };
  return covers(fails_longitudinal, longitudinal_m, sigma_longitudinal_m) &&
         covers(fails_lateral, lateral_m, sigma_lateral_m) && covers(fails_yaw, yaw_rad, sigma_yaw_rad);
}

PoseError pose_error(const Eigen::Vector3d& truth_position, const Eigen::Quaterniond& truth_orientation,
                     const Eigen::Vector3d& position, double yaw, const Thresholds& thresholds) {
  PoseError e;
  const Eigen::Matrix3d r_gt = truth_orientation.normalized().toRotationMatrix();
  const Eigen::Vector3d d = r_gt.transpose() * (position - truth_position);
  e.longitudinal_m = d.x();
  e.lateral_m = d.y();
  e.vertical_m = d.z();
  e.yaw_rad = wrap_angle(yaw - yaw_of_rotation(r_gt));
  e.fails_lateral = std::fabs(e.lateral_m) > thresholds.lateral_m;
  e.fails_longitudinal = std::fabs(e.longitudinal_m) > thresholds.longitudinal_m;
  e.fails_yaw = std::fabs(e.yaw_rad) * (180.0 / M_PI) > thresholds.yaw_deg;
  return e;
}

void ErrorStats::add(double error, bool fails) {
  ++frames;
  failed += fails;
  sum += error;
  sum_squares += error * error;
  max_abs = std::max(max_abs, std::fabs(error));
}

double ErrorStats::rmse() const { return frames ? std::sqrt(sum_squares / static_cast<double>(frames)) : 0.0; }
double ErrorStats::mean() const { return frames ? sum / static_cast<double>(frames) : 0.0; }

}  // namespace milepost
