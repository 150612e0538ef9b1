#pragma once
// IMU, GNSS and VCU models, each from the true motion. Deterministic for a given seed.
#include <optional>
#include <string>
#include <vector>

#include "milepost/sim/types.hpp"

namespace milepost::sim {

struct ImuSpec {
  double rate_hz = 100.0;
  double gyro_noise = 0.0005;          // rad/s per sample (white)
  double accel_noise = 0.02;           // m/s^2 per sample
  double gyro_bias_walk = 2e-6;        // rad/s per sqrt(s)
  double accel_bias_walk = 2e-4;       // m/s^2 per sqrt(s)
  double gyro_bias_init = 0.0002;      // rad/s, std dev of the initial bias
  double accel_bias_init = 0.01;       // m/s^2
  // The grades of INS a truck may carry: "navigation" (fibre-optic gyros), "tactical" (the
  // defaults above, a good MEMS INS) and "automotive" (consumer MEMS). Throws for other names.
  static ImuSpec grade(const std::string& name);
};

struct ImuSample {
  TimeNs t = 0;
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();   // body, rad/s
  Eigen::Vector3d specific_force = Eigen::Vector3d::Zero();     // body, m/s^2, gravity included
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();          // the truth, for tests
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
};

std::vector<ImuSample> simulate_imu(const std::vector<TruthState>& truth, const ImuSpec& spec, uint64_t seed);

struct GnssSpec {
  double rate_hz = 1.0;
  double horizontal_noise_m = 1.0;
  double vertical_noise_m = 2.0;
  // Outages: [start_s, end_s] of the drive's own time (seconds from its start) without fixes.
  std::vector<std::pair<double, double>> outages;
  int utm_zone = 14;
};

struct GnssSample {
  TimeNs t = 0;
  bool fix = true;
  double latitude = 0, longitude = 0, altitude = 0;  // WGS84 degrees, m
  double easting = 0, northing = 0;
  double horizontal_sigma = 1.0, vertical_sigma = 2.0;
};

std::vector<GnssSample> simulate_gnss(const std::vector<TruthState>& truth, const GnssSpec& spec, uint64_t seed);

}  // namespace milepost::sim
