#pragma once
// A clip pair: the mapping drive and the test drive of a scenario, each recorded as an MCAP file
// that is indistinguishable from a `milepost-record` recording of the live topics (same schemas,
// channel metadata and chunking), plus the scenario file that says what changed where.
// Deterministic: the same scenario, options and seed give the same bytes.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <milepost/msg/types.hpp>

#include "milepost/sim/lidar.hpp"
#include "milepost/sim/scenario.hpp"
#include "milepost/sim/sensors.hpp"
#include "milepost/sim/truck.hpp"
#include "milepost/sim/world.hpp"

namespace milepost::sim {

struct ClipProgress {
  std::string drive;      // "mapping" or "test"
  int scan = 0;           // scans done in this drive
  int scans = 0;          // scans of this drive
  double distance_m = 0;  // driven so far in this drive
};

struct ClipOptions {
  uint64_t seed = 1;
  double length_m = 0.0;          // 0: the scenario's own length
  std::string rig_preset = "default";
  std::string imu_grade = "tactical";  // ImuSpec::grade
  std::string out_dir = ".";
  std::function<void(const ClipProgress&)> progress;  // optional, called after each scan
};

struct DriveSummary {
  std::string file;      // the .mcap
  int scans = 0;
  double distance_m = 0.0;
  uint64_t bytes = 0;
  uint64_t points = 0;
};

struct ClipResult {
  DriveSummary mapping, test;
  std::string scenario_file;  // the scenario.yaml copy in out_dir
};

// The streams of one drive, everything but the scans (computed scan by scan when written).
struct DriveData {
  std::unique_ptr<World> world;
  DriveLog log;
  std::vector<ImuSample> imu;
  ImuSpec imu_spec;  // what the IMU messages' covariances say
  std::vector<GnssSample> gnss;
  std::vector<TimeNs> scan_stamps;  // 10 Hz, each with a full sweep of truth before it
  uint64_t scan_seed = 0;
};

// Builds the world of one drive and simulates the truck and the non-LiDAR sensors.
DriveData prepare_drive(const Scenario& scenario, DriveKind kind, const ClipOptions& options,
                        double rig_rate_hz = 10.0);

// Simulates the scans of a prepared drive and writes every stream to `path` in time order.
DriveSummary record_drive(DriveData& drive, const LidarRig& rig, const std::string& path, const std::string& name,
                          const std::function<void(const ClipProgress&)>& progress = {});

// Writes both drives (mapping.mcap, test.mcap) and scenario.yaml into options.out_dir.
ClipResult generate_clip_pair(const Scenario& scenario, const ClipOptions& options);

// The messages of the contract's topics, as the sensors publish them (seq = per-topic counter).
// A cloud over the contract's POINT_CLOUD_MAX_POINTS (the paper rig) is thinned by a fixed stride.
msg::GroundTruth to_message(const TruthState& s, uint64_t seq);
msg::Imu to_message(const ImuSample& s, const ImuSpec& spec, uint64_t seq);
msg::GnssFix to_message(const GnssSample& s, const GnssSpec& spec, uint64_t seq);
msg::VehicleCommand to_message(const CommandSample& s, uint64_t seq);
msg::PointCloud to_message(const Scan& scan, uint64_t seq);

// The scenario as YAML the loader reads back (every key, the changes included).
std::string scenario_yaml(const Scenario& scenario);

}  // namespace milepost::sim
