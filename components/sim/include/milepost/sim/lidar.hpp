#pragma once
// Spinning LiDAR units on the truck and the merged 10 Hz scan the localizer consumes. Each point
// is measured at its own time within the sweep from where the truck is at that moment (ego motion
// during the sweep), and expressed in the body frame at that moment: the raw data a deskew step
// has to correct, with the per-point time offset to do it.
#include <string>
#include <vector>

#include "milepost/sim/types.hpp"
#include "milepost/sim/world.hpp"

namespace milepost::sim {

struct LidarUnit {
  std::string name;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // in the body frame, m
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();          // mounting roll, pitch, yaw, rad
  int rings = 32;
  double min_elevation_deg = -25.0, max_elevation_deg = 15.0;
  int azimuth_steps = 1024;             // per revolution
  double min_range = 1.0, max_range = 120.0;
  double range_noise = 0.02;            // m, std dev
  double dropout = 0.02;                // probability a return is lost
  double intensity_noise = 0.05;        // relative
  // Horizontal field of view kept, deg (side units see one side only); 360 = all.
  double fov_center_deg = 0.0, fov_width_deg = 360.0;
};

struct LidarRig {
  std::vector<LidarUnit> units;
  double rate_hz = 10.0;
  // "default": 4 x 32 rings, 1024 steps (everyday runs); "paper": 4 x 128 rings, 2048 steps.
  static LidarRig preset(const std::string& name);
};

struct ScanPoint {
  float x, y, z;        // body frame at the point's own time
  float intensity;      // 0..255
  uint16_t ring;
  uint8_t unit;
  float time_offset;    // s from the scan time (negative: earlier)
  // For tests and pictures (not published): what was hit.
  uint32_t object_id;
  Material material;
};

struct Scan {
  TimeNs stamp = 0;  // scan time = the end of the sweep
  std::vector<ScanPoint> points;
};

// Intensity (0..255) of a return from a surface of material `m` at range r with incidence angle
// `cos_incidence`; `noise` is a standard normal draw. Blooming: retroreflective returns saturate.
float intensity_model(Material m, double range, double cos_incidence, double noise);

// One sweep of every unit ending at `stamp`, the truck following `truth`.
Scan simulate_scan(const World& world, const LidarRig& rig, const std::vector<TruthState>& truth,
                   TimeNs stamp, TimeNs clip_start, uint64_t seed);

}  // namespace milepost::sim
