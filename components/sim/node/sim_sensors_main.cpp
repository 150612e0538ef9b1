// milepost-sim-sensors: the sensors process of the launch graphs. Generates the test drive of a
// scenario and publishes its streams (LiDAR, IMU, GNSS, VCU commands, ground truth) live, paced by
// the wall clock; the stamps are the drive's own sensor time. Scans are computed ahead on a
// worker thread, so the publisher only waits for the clock.
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <limits>
#include <mutex>
#include <thread>

#include "milepost/common/node_main.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/sim/clip.hpp"

namespace milepost {
namespace {

namespace fs = std::filesystem;

struct SimSensorsConfig {
  std::string scenario = "highway_1";  // catalog name or path to a scenario file
  int seed = 1;
  double length_m = 1000.0;  // 0: the scenario's own length
  std::string preset = "default";
  double rate_scale = 1.0;  // 2 = twice real time
  int lookahead_scans = 50;
  int preroll_scans = 20;  // scans cast before the clock starts
  bool stop_at_end = true;  // leave when the drive is over

  static void describe(config::Schema<SimSensorsConfig>& s) {
    s.field("scenario", &SimSensorsConfig::scenario, "scenario name in the catalog or path to a scenario file");
    s.field("seed", &SimSensorsConfig::seed, "random seed").range(0, 1000000000);
    s.field("length_m", &SimSensorsConfig::length_m, "drive length, m (0: the scenario's)").range(0.0, 200000.0);
    s.field("preset", &SimSensorsConfig::preset, "LiDAR rig preset").one_of({"default", "paper"});
    s.field("rate_scale", &SimSensorsConfig::rate_scale, "playback speed relative to real time").range(0.01, 100.0);
    s.field("lookahead_scans", &SimSensorsConfig::lookahead_scans, "scans computed ahead").range(1, 1000);
    s.field("preroll_scans", &SimSensorsConfig::preroll_scans, "scans cast before publishing starts").range(0, 1000);
    s.field("stop_at_end", &SimSensorsConfig::stop_at_end, "stop the node when the drive ends");
  }
};

sim::Scenario find_scenario(const std::string& which) {
  if (fs::is_regular_file(which)) return sim::load_scenario(which);
  const fs::path in_catalog = fs::path(MILEPOST_SCENARIOS_DIR) / (which + ".yaml");
  if (fs::exists(in_catalog)) return sim::load_scenario(in_catalog.string());
  throw cli::UsageError("unknown scenario '" + which + "': neither a file nor a name in " MILEPOST_SCENARIOS_DIR);
}

// Scans in order, computed ahead of the publisher within a bounded queue.
class ScanPipeline {
 public:
  ScanPipeline(const sim::DriveData& drive, const sim::LidarRig& rig, size_t lookahead)
      : drive_(drive), rig_(rig), lookahead_(lookahead), thread_([this] { run(); }) {}
  ~ScanPipeline() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  // The next scan; false once stopped.
  bool next(sim::Scan& out) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return stop_ || !ready_.empty(); });
    if (ready_.empty()) return false;
    out = std::move(ready_.front());
    ready_.pop_front();
    cv_.notify_all();
    return true;
  }
  // Blocks until `n` scans are ready (or all of them, or stop).
  void wait_ready(size_t n) {
    std::unique_lock<std::mutex> lock(mutex_);
    n = std::min({n, lookahead_, drive_.scan_stamps.size()});
    cv_.wait(lock, [&] { return stop_ || ready_.size() >= n; });
  }
  void stop() {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    cv_.notify_all();
  }

 private:
  void run() {
    const auto& truth = drive_.log.truth;
    for (const sim::TimeNs stamp : drive_.scan_stamps) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [this] { return stop_ || ready_.size() < lookahead_; });
        if (stop_) return;
      }
      sim::Scan scan = sim::simulate_scan(*drive_.world, rig_, truth, stamp, truth.front().t, drive_.scan_seed);
      std::lock_guard<std::mutex> lock(mutex_);
      ready_.push_back(std::move(scan));
      cv_.notify_all();
    }
  }

  const sim::DriveData& drive_;
  const sim::LidarRig& rig_;
  const size_t lookahead_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<sim::Scan> ready_;
  bool stop_ = false;
  std::thread thread_;
};

int run(Node& node, const SimSensorsConfig& cfg, const cli::ArgParser&) {
  const sim::Scenario scenario = find_scenario(cfg.scenario);
  sim::ClipOptions options;
  options.seed = static_cast<uint64_t>(cfg.seed);
  options.length_m = cfg.length_m;
  const sim::LidarRig rig = sim::LidarRig::preset(cfg.preset);
  LOG_INFO << "generating the test drive of " << scenario.name;
  const sim::DriveData drive = sim::prepare_drive(scenario, sim::DriveKind::Test, options, rig.rate_hz);
  if (drive.log.truth.empty()) throw std::runtime_error("the drive of " + scenario.name + " is empty");

  auto qos = [](const std::string& t) { return find_topic(t)->qos; };
  auto pub_points = node.advertise<msg::PointCloud>(topics::kLidarPoints, qos(topics::kLidarPoints));
  auto pub_imu = node.advertise<msg::Imu>(topics::kImu, qos(topics::kImu));
  auto pub_gnss = node.advertise<msg::GnssFix>(topics::kGnss, qos(topics::kGnss));
  auto pub_cmd = node.advertise<msg::VehicleCommand>(topics::kVehicleCommand, qos(topics::kVehicleCommand));
  auto pub_gt = node.advertise<msg::GroundTruth>(topics::kGroundTruth, qos(topics::kGroundTruth));
  Counter& sent = node.counter("messages sent");
  Counter& late = node.counter("scans late");

  ScanPipeline scans(drive, rig, static_cast<size_t>(cfg.lookahead_scans));
  // The clock starts once the first scans are ready, so a slow machine has a head start.
  scans.wait_ready(static_cast<size_t>(cfg.preroll_scans));
  const auto wall0 = std::chrono::steady_clock::now();
  const sim::TimeNs t0 = drive.log.truth.front().t;
  std::atomic<bool> stopping{false};
  auto wait_for = [&](sim::TimeNs t) {
    const auto due = wall0 + std::chrono::nanoseconds(static_cast<int64_t>(static_cast<double>(t - t0) / cfg.rate_scale));
    while (!stopping && std::chrono::steady_clock::now() < due) {
      std::this_thread::sleep_for(
          std::min<std::chrono::steady_clock::duration>(due - std::chrono::steady_clock::now(), std::chrono::milliseconds(50)));
    }
    return due;
  };
  std::atomic<int> streams_running{2};
  auto stream_done = [&] {
    if (--streams_running == 0 && cfg.stop_at_end && !stopping) {
      LOG_INFO << "drive over";
      shutdown::request();
    }
  };
  // The 100/50/1 Hz streams never wait for the LiDAR.
  std::thread motion_streams([&] {
    const auto& truth = drive.log.truth;
    const auto& cmds = drive.log.commands;
    const sim::ImuSpec imu_spec;
    const sim::GnssSpec gnss_spec;
    size_t i_gt = 0, i_imu = 0, i_cmd = 0, i_gnss = 0;
    constexpr sim::TimeNs kNever = std::numeric_limits<sim::TimeNs>::max();
    while (!stopping) {
      const sim::TimeNs t_gt = i_gt < truth.size() ? truth[i_gt].t : kNever;
      const sim::TimeNs t_imu = i_imu < drive.imu.size() ? drive.imu[i_imu].t : kNever;
      const sim::TimeNs t_cmd = i_cmd < cmds.size() ? cmds[i_cmd].t : kNever;
      const sim::TimeNs t_gnss = i_gnss < drive.gnss.size() ? drive.gnss[i_gnss].t : kNever;
      const sim::TimeNs t = std::min({t_gt, t_imu, t_cmd, t_gnss});
      if (t == kNever) break;
      wait_for(t);
      if (stopping) break;
      bool ok = false;
      if (t == t_gt) {
        ok = pub_gt->publish(sim::to_message(truth[i_gt], i_gt));
        ++i_gt;
      } else if (t == t_imu) {
        ok = pub_imu->publish(sim::to_message(drive.imu[i_imu], imu_spec, i_imu));
        ++i_imu;
      } else if (t == t_cmd) {
        ok = pub_cmd->publish(sim::to_message(cmds[i_cmd], i_cmd));
        ++i_cmd;
      } else {
        ok = pub_gnss->publish(sim::to_message(drive.gnss[i_gnss], gnss_spec, i_gnss));
        ++i_gnss;
      }
      if (ok) sent++;
    }
    stream_done();
  });
  // Scans go out at their time, or as soon as they are cast when the machine is too slow
  // for real time (counted as late).
  std::thread lidar_stream([&] {
    const auto period = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / rig.rate_hz / cfg.rate_scale));
    for (size_t k = 0; k < drive.scan_stamps.size() && !stopping; ++k) {
      const auto due = wait_for(drive.scan_stamps[k]);
      sim::Scan scan;
      if (!scans.next(scan)) break;
      if (std::chrono::steady_clock::now() > due + period / 2) late++;
      if (pub_points->publish(sim::to_message(scan, k))) sent++;
    }
    stream_done();
  });
  node.spin();
  stopping = true;
  scans.stop();
  motion_streams.join();
  lidar_stream.join();
  return 0;
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  milepost::NodeMainSpec spec;
  spec.program = "milepost-sim-sensors";
  spec.component = "sim_sensors";
  spec.summary = "Publishes the simulated test drive of a scenario live: LiDAR, IMU, GNSS, VCU commands, ground truth.";
  return milepost::run_node<milepost::SimSensorsConfig>(argc, argv, spec, milepost::run);
}
