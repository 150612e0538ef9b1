#include "milepost/common/topics.hpp"

#include <sstream>

namespace milepost {

const std::vector<TopicSpec>& system_topics() {
  static const std::vector<TopicSpec> table = {
      {topics::kLidarPoints, "milepost::msg::PointCloud", 10.0, QosPreset::Sensor, "sensors",
       "merged cloud of all LiDAR units, body frame, per-point time"},
      {topics::kImu, "milepost::msg::Imu", 100.0, QosPreset::Sensor, "sensors",
       "INS angular rate and specific force, body frame"},
      {topics::kGnss, "milepost::msg::GnssFix", 1.0, QosPreset::Sensor, "sensors",
       "GNSS fix (lat/lon and UTM); bootstrap only"},
      {topics::kVehicleCommand, "milepost::msg::VehicleCommand", 50.0, QosPreset::Sensor, "sensors",
       "steering and acceleration commands, VCU speed and steering angle"},
      {topics::kLidarPose, "milepost::msg::LidarPose", 10.0, QosPreset::State, "lidar_localizer",
       "LiDAR pose at the scan time, covariance, per-likelihood diagnostics"},
      {topics::kEskf, "milepost::msg::Pva", 100.0, QosPreset::State, "eskf",
       "ESKF position, velocity, attitude, covariance"},
      {topics::kOutput, "milepost::msg::LocalizationOutput", 100.0, QosPreset::State, "control_ekf",
       "Control EKF estimate for downstream control"},
      {topics::kGroundTruth, "milepost::msg::GroundTruth", 100.0, QosPreset::State, "sensors",
       "true pose and twist (simulator or offline ground-truth pipeline)"},
      {topics::kDiagnostics, "milepost::msg::Diagnostics", 1.0, QosPreset::State, "every node",
       "heartbeat per node: level, message, counters"},
  };
  return table;
}

const TopicSpec* find_topic(const std::string& name) {
  for (const auto& t : system_topics()) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::string contract_markdown() {
  std::ostringstream out;
  out << "| topic | type | rate | QoS | publisher |\n|---|---|---|---|---|\n";
  for (const auto& t : system_topics()) {
    const QosSpec q = qos_spec(t.qos);
    out << "| `" << t.name << "` | `" << t.type << "` | " << t.rate_hz << " Hz | "
        << (q.reliable ? "reliable" : "best-effort") << (q.transient_local ? ", transient-local" : "")
        << ", depth " << q.depth << " | " << t.publisher << " |\n";
  }
  return out.str();
}

}  // namespace milepost
