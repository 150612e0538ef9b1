#pragma once
// The topic contract of the system (DESIGN.md section 1): name, type, nominal rate and QoS.
// A process can be swapped for another implementation as long as it keeps to this table; the
// README's topic table is checked against it by a test.
#include <string>
#include <vector>

#include "milepost/common/qos.hpp"

namespace milepost {

struct TopicSpec {
  std::string name;       // DDS topic name ("/sensors/imu"); the ROS 2 bridge adds "rt/"
  std::string type;       // fully qualified IDL type ("milepost::msg::Imu")
  double rate_hz;         // nominal rate; 0 = event-driven
  QosPreset qos;
  std::string publisher;  // the process that publishes it
  std::string description;
};

namespace topics {
inline const std::string kLidarPoints = "/sensors/lidar/points";
inline const std::string kImu = "/sensors/imu";
inline const std::string kGnss = "/sensors/gnss";
inline const std::string kVehicleCommand = "/vehicle/command";
inline const std::string kLidarPose = "/localization/lidar_pose";
inline const std::string kEskf = "/localization/eskf";
inline const std::string kOutput = "/localization/output";
inline const std::string kGroundTruth = "/ground_truth/pose";
inline const std::string kDiagnostics = "/diagnostics";
}  // namespace topics

const std::vector<TopicSpec>& system_topics();
// nullptr when `name` is not in the contract.
const TopicSpec* find_topic(const std::string& name);
// The contract as a Markdown table (the README's topic table).
std::string contract_markdown();

}  // namespace milepost
