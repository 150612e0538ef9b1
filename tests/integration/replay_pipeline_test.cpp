// The stack end to end (issue: the loop of the paper's Fig. 2): a short simulated clip through
// milepost-offline (twice: the same bytes) and through launch_configs/replay.yaml's five
// processes; both pass the paper's metrics and agree with each other.
#include "milepost/common/time.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/mapping/drive_map.hpp"
#include "milepost/mapping/manifest.hpp"
#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/sim/clip.hpp"
#include "process_util.hpp"

#include <milepost/msg/serialization.hpp>
#include <milepost/msg/types.hpp>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <map>

namespace milepost {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::spawn;
using testing::wait_exit;

const std::string kBin = MILEPOST_BIN_DIR;
const std::string kSrc = MILEPOST_SOURCE_DIR;

struct Pose {
  Eigen::Vector3d p;
  double yaw;
};

std::map<TimeNs, Pose> lidar_poses(const std::string& path) {
  std::map<TimeNs, Pose> out;
  mcap::IndexedReader reader(path);
  mcap::ReadMessagesOptions opt;
  opt.topics = {topics::kLidarPose};
  msg::LidarPose m;
  reader.read_messages(opt, [&](const mcap::MessageView& v) {
    msg::deserialize(v.message.data, m, "lidar pose");
    const auto& q = m.pose().orientation();
    const Eigen::Quaterniond qq(q.w(), q.x(), q.y(), q.z());
    const Eigen::Matrix3d R = qq.toRotationMatrix();
    out[from_msg_time(m.header().stamp())] = {{m.pose().position().x(), m.pose().position().y(), m.pose().position().z()},
                                              std::atan2(R(1, 0), R(0, 0))};
    return true;
  });
  return out;
}

int run(const std::vector<std::string>& argv, const std::string& log, int timeout_s = 600,
        const std::vector<std::string>& env = {}) {
  const pid_t pid = spawn(argv, env, log);
  EXPECT_GT(pid, 0) << argv[0];
  return wait_exit(pid, std::chrono::seconds(timeout_s));
}

class ReplayPipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("milepost-replay-pipeline-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    sim::ClipOptions o;
    o.length_m = 200.0;
    o.out_dir = dir_.string();
    sim::generate_clip_pair(sim::load_scenario(kSrc + "/components/sim/scenarios/highway_1.yaml"), o);
    mapping::MapBuilder builder;
    mapping::add_drive(builder, (dir_ / "mapping.mcap").string(), mapping::DriveMapOptions{});
    mapping::write_map((dir_ / "map").string(), builder.build(), mapping::ManifestInfo{14, mapping::Hemisphere::North, "unknown", {"mapping.mcap"}, {}});
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string path(const std::string& name) { return (dir_ / name).string(); }
  static std::vector<std::string> offline(const std::string& out) {
    return {kBin + "/milepost-offline", "--input", path("test.mcap"), "--map", path("map"), "--out", out,
            "--localizer-config", kSrc + "/launch_configs/demo/lidar_localizer.yaml", "--eskf-config",
            kSrc + "/launch_configs/eskf.yaml", "--control-ekf-config", kSrc + "/launch_configs/control_ekf.yaml"};
  }
  static fs::path dir_;
};
fs::path ReplayPipelineTest::dir_;

TEST_F(ReplayPipelineTest, OfflineRunnerIsDeterministicAndPassesTheMetrics) {
  ASSERT_EQ(run(offline(path("offline_a.mcap")), path("offline_a.log")), 0) << read_file(path("offline_a.log"));
  ASSERT_EQ(run(offline(path("offline_b.mcap")), path("offline_b.log")), 0) << read_file(path("offline_b.log"));
  EXPECT_EQ(read_file(path("offline_a.mcap")), read_file(path("offline_b.mcap"))) << "same input, same bytes";
  for (const std::string& topic : {topics::kOutput, topics::kEskf, topics::kLidarPose}) {
    const int rc = run({kBin + "/milepost-eval", "--truth", path("test.mcap"), "--estimate", path("offline_a.mcap"),
                        "--topic", topic, "--from-first-ok"},
                       path("eval_offline.log"));
    EXPECT_EQ(rc, 0) << topic << "\n" << read_file(path("eval_offline.log"));
  }
}

TEST_F(ReplayPipelineTest, FiveProcessesAgreeWithTheOfflineRunner) {
  if (!fs::exists(path("offline_a.mcap"))) {
    ASSERT_EQ(run(offline(path("offline_a.mcap")), path("offline_a.log")), 0) << read_file(path("offline_a.log"));
  }
  const std::vector<std::string> env = {"MILEPOST_REPLAY_INPUT=" + path("test.mcap"), "MILEPOST_REPLAY_MAP=" + path("map"),
                                        "MILEPOST_REPLAY_OUTPUT=" + path("run.mcap"), "MILEPOST_REPLAY_RATE=0.5",
                                        "MILEPOST_DOMAIN_ID=" + std::to_string(testing::unique_domain(150))};
  ASSERT_EQ(run({kBin + "/milepost-launch", kSrc + "/launch_configs/replay.yaml"}, path("launch.log"), 300, env), 0)
      << read_file(path("launch.log"));
  const int rc = run({kBin + "/milepost-eval", "--truth", path("test.mcap"), "--estimate", path("run.mcap"), "--from-first-ok"},
                     path("eval_run.log"));
  EXPECT_EQ(rc, 0) << read_file(path("eval_run.log"));

  const auto live = lidar_poses(path("run.mcap"));
  const auto off = lidar_poses(path("offline_a.mcap"));
  ASSERT_GT(live.size(), 20u);
  // The five processes see the same data in another timing: a LiDAR pose reaches the ESKF after
  // some IMU samples, and the node's tiles arrive from a background loader, so the next scan's prior
  // (the grid's centre) and window can differ, and the pose sampling answers to a fraction of its
  // 5 cm grid step. Measured: median 0.8-1.5 cm, max 8-9 cm, yaw 0.005-0.013 deg. Hence the bounds
  // below, which a wiring fault (metres, or scans missing) would break.
  std::vector<double> d_m;
  double worst_deg = 0.0;
  for (const auto& [t, p] : live) {
    auto it = off.find(t);
    if (it == off.end()) continue;
    d_m.push_back((p.p - it->second.p).head<2>().norm());
    worst_deg = std::max(worst_deg, std::abs(std::remainder(p.yaw - it->second.yaw, 2 * M_PI)) * 180.0 / M_PI);
  }
  ASSERT_GT(d_m.size(), live.size() * 8 / 10) << "most live scans were localized offline too";
  std::sort(d_m.begin(), d_m.end());
  const double median = d_m[d_m.size() / 2], worst = d_m.back();
  std::printf("%zu scans compared: median %.4f m, max %.4f m, yaw max %.4f deg\n", d_m.size(), median, worst, worst_deg);
  EXPECT_LT(median, 0.03);
  EXPECT_LT(worst, 0.10);
  EXPECT_LT(worst_deg, 0.02);
}

}  // namespace
}  // namespace milepost
