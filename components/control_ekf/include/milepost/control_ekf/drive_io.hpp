#pragma once
// Normal-driving data for identification, from a recording (MCAP, as milepost-record or
// milepost-sim writes it): the commands from /vehicle/command and the state from
// /ground_truth/pose (GroundTruth) or /localization/eskf (Pva), or any topic of either type.
#include <string>
#include <vector>

#include "milepost/control_ekf/sindy.hpp"

namespace milepost::control_ekf {

struct DriveReadOptions {
  std::string state_topic = "/ground_truth/pose";
  std::string command_topic = "/vehicle/command";
};

// One DriveSample per state message, in stamp order, with the command in force at its stamp;
// samples before the first command are left out. Throws std::runtime_error naming the file for a
// file that cannot be read, a missing topic or a topic of another type.
std::vector<DriveSample> read_drive(const std::string& mcap_path, const DriveReadOptions& options = {});

}  // namespace milepost::control_ekf
