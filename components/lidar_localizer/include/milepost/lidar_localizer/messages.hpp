#pragma once
// Conversions between the localizer's types and the IDL messages (idl/Sensors.idl,
// idl/Localization.idl), and the ground-truth track of a recorded drive.
#include "milepost/common/time.hpp"
#include "milepost/lidar_localizer/localizer.hpp"

#include <milepost/msg/types.hpp>

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace milepost::lidar_localizer {

// Throws std::runtime_error when the fields have different lengths.
RawScan scan_from_msg(const msg::PointCloud& cloud);

// roll, pitch, yaw of R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Vector3d roll_pitch_yaw(const Eigen::Quaterniond& q);
Eigen::Quaterniond quaternion_from_rpy(double roll, double pitch, double yaw);

void fill_lidar_pose(const LocalizationResult& r, const Prior& prior, const msg::Header& scan_header, uint64_t dropped_scans,
                     msg::LidarPose* out);
// A scan that was not localized (no prior yet): LOST with the reason and NaN for the pose and
// covariance, so every scan has its LidarPose and a reader can tell a scan the localizer passed
// over from one it never saw.
void fill_unlocalized_lidar_pose(const msg::Header& scan_header, msg::StatusReason reason, Mode mode, uint64_t dropped_scans,
                                 msg::LidarPose* out);

struct TruthSample {
  TimeNs t = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d velocity_body = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_body = Eigen::Vector3d::Zero();
};

// /ground_truth/pose of a recording, interpolated (linear position, slerp attitude, no extrapolation).
class TruthTrack {
 public:
  // Throws std::runtime_error naming the file when it has no ground truth.
  explicit TruthTrack(const std::string& mcap_path);
  bool at(TimeNs t, TruthSample* out) const;
  size_t size() const { return samples_.size(); }

 private:
  std::vector<TruthSample> samples_;
};

}  // namespace milepost::lidar_localizer
