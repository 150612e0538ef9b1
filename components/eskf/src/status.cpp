// The ESKF's status: OK / DEGRADED / LOST from the time since the last accepted LiDAR pose and
// from the covariance (StatusConfig).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <climits>
#include <cmath>

#include "eskf_internal.hpp"
#include "milepost/eskf/eskf.hpp"

namespace milepost::eskf {

using detail::kDeg;

namespace {

struct PlanarStds {
  double longitudinal, lateral, yaw_deg;
};

PlanarStds planar_stds(const NominalState& x, const ErrorCovariance& P) {
  const Eigen::Vector3d forward = x.R.col(0);
  const Eigen::Vector2d along = Eigen::Vector2d(forward.x(), forward.y()).normalized();
  const Eigen::Vector2d across(-along.y(), along.x());
  const Eigen::Matrix2d Pxy = P.block<2, 2>(kP, kP);
  return {std::sqrt(std::max(0.0, along.dot(Pxy * along))), std::sqrt(std::max(0.0, across.dot(Pxy * across))),
          std::sqrt(std::max(0.0, P(kTheta + 2, kTheta + 2))) / kDeg};
}

}  // namespace

bool Eskf::covariance_degraded(const NominalState& x, const ErrorCovariance& P, const StatusConfig& c) {
  const PlanarStds s = planar_stds(x, P);
  return s.longitudinal > c.degraded_longitudinal_std_m || s.lateral > c.degraded_lateral_std_m ||
         s.yaw_deg > c.degraded_yaw_std_deg;
}

int Eskf::confident_poses_since_degraded() const {
  int n = 0;
  for (auto it = measurements_.rbegin(); it != measurements_.rend(); ++it) {
    if (it->outcome == Outcome::Pending) continue;
    if (accepted(it->outcome) && it->confident) ++n;
    if (it->prior_degraded) return n;
  }
  return std::numeric_limits<int>::max();  // none in the history
}

EskfStatus Eskf::status() const {
  EskfStatus s;
  if (!started()) return s;
  const StatusConfig& c = config_.status;
  const ErrorCovariance& P = covariance();
  s.time_since_lidar_s = to_seconds(time() - last_accepted_time());
  s.position_std_m = std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(
                                                 P.block<2, 2>(kP, kP), Eigen::EigenvaluesOnly)
                                                 .eigenvalues()
                                                 .maxCoeff()));
  const PlanarStds planar = planar_stds(state(), P);
  s.yaw_std_deg = planar.yaw_deg;
  s.longitudinal_std_m = planar.longitudinal;
  s.lateral_std_m = planar.lateral;
  s.status = msg::STATUS_OK;
  s.reason = msg::REASON_NONE;
  const bool cov_lost = s.position_std_m > c.lost_position_std_m || s.yaw_std_deg > c.lost_yaw_std_deg;
  const bool cov_degraded = covariance_degraded(state(), P, c);
  if (s.time_since_lidar_s > c.lost_after_s) {
    s.status = msg::STATUS_LOST;
    s.reason = msg::REASON_MEASUREMENT_TIMEOUT;
  } else if (cov_lost) {
    s.status = msg::STATUS_LOST;
    s.reason = msg::REASON_COVARIANCE_TOO_LARGE;
  } else if (s.time_since_lidar_s > c.degraded_after_s) {
    s.status = msg::STATUS_DEGRADED;
    s.reason = msg::REASON_MEASUREMENT_TIMEOUT;
  } else if (cov_degraded) {
    s.status = msg::STATUS_DEGRADED;
    s.reason = msg::REASON_COVARIANCE_TOO_LARGE;
  } else if (!confirmed_) {
    s.status = msg::STATUS_DEGRADED;
    s.reason = msg::REASON_NOT_INITIALIZED;  // no confident pose since the start
  } else if (c.reconfirm_poses > 0 && confident_poses_since_degraded() < c.reconfirm_poses) {
    s.status = msg::STATUS_DEGRADED;  // the covariance was too large, and too few poses confirm it since
    s.reason = msg::REASON_COVARIANCE_TOO_LARGE;
  }
  return s;
}

}  // namespace milepost::eskf
