#pragma once
// A localization estimate in the form the evaluation needs, from any of the three localization
// outputs of the contract (LidarPose, Pva, LocalizationOutput), with the x / y / yaw block of the
// covariance the message reports and the frame that block is expressed in.
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <milepost/msg/types.hpp>

#include "milepost/common/time.hpp"

namespace milepost::evaluation {

enum class EstimateType { LidarPose, Pva, LocalizationOutput };

// "milepost::msg::LidarPose", ...
std::string type_name(EstimateType type);


// How the covariance's x / y / yaw are defined, so the NEES uses the same error.
enum class CovarianceFrame {
  // LidarPose: the right perturbation at the reported pose (IDL Localization.idl): the position
  // error in the estimate's body frame, the attitude error Log(R_est^T R_true).
  BodyRightPerturbation,
  // Pva: the ESKF error state: position error in the world frame, attitude as the right
  // perturbation Log(R_est^T R_true).
  WorldPositionRightAttitude,
  // LocalizationOutput: the Control EKF state (x, y, psi): world position, heading difference.
  WorldHeading,
};

struct EstimateSample {
  TimeNs stamp = 0;  // header stamp (sensor time)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  msg::LocalizationStatus status = msg::STATUS_OK;  // never outside the enumeration
  // Covariance of (x, y, yaw) in `frame`; a dimension whose variance is not positive and finite
  // is taken as not reported.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  CovarianceFrame frame = CovarianceFrame::BodyRightPerturbation;
};

EstimateSample from_message(const msg::LidarPose& m);
EstimateSample from_message(const msg::Pva& m);
EstimateSample from_message(const msg::LocalizationOutput& m);

}  // namespace milepost::evaluation
