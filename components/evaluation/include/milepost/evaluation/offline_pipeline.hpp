#pragma once
// The offline runner: the LiDAR localizer, the ESKF and the Control EKF as libraries in one
// process over a recording (DESIGN.md section 1: any process can be replayed), in message order,
// writing their outputs as MCAP. Deterministic: the same input gives the same output bytes. The
// components are wired as the nodes are: the localizer's prior is the ESKF's published state at the
// scan time, each LiDAR pose goes back into the ESKF, each ESKF state into the Control EKF.
#include "milepost/control_ekf/node_config.hpp"
#include "milepost/eskf/config.hpp"
#include "milepost/lidar_localizer/node_config.hpp"

#include <milepost/msg/types.hpp>

#include <cstdint>
#include <functional>
#include <vector>
#include <string>

namespace milepost::eskf {
class Eskf;
}  // namespace milepost::eskf

namespace milepost::evaluation {

struct OfflineInputs {
  std::string recording;         // MCAP with /sensors/imu, /sensors/lidar/points, /sensors/gnss, /vehicle/command
  std::string output;            // MCAP to write
  lidar_localizer::LidarLocalizerNodeConfig localizer;  // map_dir must be set
  eskf::EskfConfig eskf;
  control_ekf::ControlEkfNodeConfig control_ekf;
  std::string control_ekf_model;  // resolved model file path
  double duration_s = 0.0;        // 0: the whole recording
  // Called with the filter and the sample after each IMU sample it took, before its output is
  // written: a test can move the state there (a fault the filter must recover from).
  std::function<void(eskf::Eskf&, const msg::Imu&)> after_imu;
};

struct OfflineStats {
  uint64_t imu = 0, scans = 0, scans_localized = 0, scans_without_prior = 0, gnss = 0, commands = 0;
  uint64_t lidar_poses = 0, eskf_states = 0, outputs = 0;
  uint64_t lidar_ok = 0, lidar_degraded = 0, lidar_lost = 0, wide_searches = 0;
  double localizer_ms_total = 0.0;
};

// The three components' configurations from their files (as the nodes read them) with
// "COMPONENT.KEY=VALUE" overrides, COMPONENT one of lidar_localizer, eskf, control_ekf (the
// process names of a launch file); the Control EKF's model resolved beside its config. Throws
// std::invalid_argument on an override of another form, config::ConfigError on a bad file or key.
OfflineInputs load_offline_configs(const std::string& localizer_config, const std::string& eskf_config,
                                   const std::string& control_ekf_config, const std::vector<std::string>& overrides);

// Throws std::runtime_error naming the file on unreadable input.
OfflineStats run_offline(const OfflineInputs& in, const std::function<void(const OfflineStats&)>& progress = {});

}  // namespace milepost::evaluation
