#include "milepost/evaluation/estimate.hpp"

#include <milepost/msg/eigen.hpp>

#include <array>

namespace milepost::evaluation {
namespace {

Eigen::Vector3d position_of(const msg::Pose& p) { return msg::to_eigen(p.position()); }
Eigen::Quaterniond orientation_of(const msg::Pose& p) { return msg::to_eigen(p.orientation()); }

// A value outside the enumeration (a corrupt or newer recording) counts as LOST.
msg::LocalizationStatus status_of(msg::LocalizationStatus s) {
  return s == msg::STATUS_OK || s == msg::STATUS_DEGRADED ? s : msg::STATUS_LOST;
}

// The (x, y, yaw) block of a row-major n x n covariance whose x, y and yaw sit at rows i.
template <size_t N>
Eigen::Matrix3d block_of(const std::array<double, N>& cov, size_t n, const std::array<size_t, 3>& rows) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out(r, c) = cov[rows[r] * n + rows[c]];
  }
  return out;
}

template <typename M>
EstimateSample common_fields(const M& m) {
  EstimateSample s;
  s.stamp = from_msg_time(m.header().stamp());
  s.position = position_of(m.pose());
  s.orientation = orientation_of(m.pose());
  s.status = status_of(m.status());
  return s;
}

}  // namespace

std::string type_name(EstimateType type) {
  switch (type) {
    case EstimateType::LidarPose:
      return "milepost::msg::LidarPose";
    case EstimateType::Pva:
      return "milepost::msg::Pva";
    case EstimateType::LocalizationOutput:
      return "milepost::msg::LocalizationOutput";
  }
  return "";
}

EstimateSample from_message(const msg::LidarPose& m) {
  EstimateSample s = common_fields(m);
  // x, y, z, roll, pitch, yaw
  s.covariance = block_of(m.covariance(), 6, {0, 1, 5});
  s.frame = CovarianceFrame::BodyRightPerturbation;
  return s;
}

EstimateSample from_message(const msg::Pva& m) {
  EstimateSample s = common_fields(m);
  // position (0..2), velocity (3..5), attitude (6..8)
  s.covariance = block_of(m.covariance(), 9, {0, 1, 8});
  s.frame = CovarianceFrame::WorldPositionRightAttitude;
  return s;
}

EstimateSample from_message(const msg::LocalizationOutput& m) {
  EstimateSample s = common_fields(m);
  // x, y, v, psi, r, a
  s.covariance = block_of(m.covariance(), 6, {0, 1, 3});
  s.frame = CovarianceFrame::WorldHeading;
  return s;
}

}  // namespace milepost::evaluation
