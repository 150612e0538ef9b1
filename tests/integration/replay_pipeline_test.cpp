// The stack end to end (issue: the loop of the paper's Fig. 2): a short simulated clip through
// milepost-offline (twice: the same bytes) and through launch_configs/replay.yaml's five
// processes; both pass the paper's metrics and agree with each other.
#include "milepost/common/time.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/eskf/eskf.hpp"
#include "milepost/evaluation/offline_pipeline.hpp"
#include "milepost/mapping/drive_map.hpp"
#include "milepost/mapping/manifest.hpp"
#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/sim/clip.hpp"
#include "process_util.hpp"
#include "scratch_dir.hpp"

#include <milepost/msg/serialization.hpp>
#include <milepost/msg/types.hpp>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <map>
#include <memory>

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
  uint64_t dropped_scans = 0;
  int status = 0;
};

// Every message of `topic` in a recording, by header stamp, as `to_pose` makes it.
template <typename T, typename F>
std::map<TimeNs, Pose> read_poses(const std::string& path, const std::string& topic, F to_pose) {
  std::map<TimeNs, Pose> out;
  mcap::IndexedReader reader(path);
  mcap::ReadMessagesOptions opt;
  opt.topics = {topic};
  T m;
  reader.read_messages(opt, [&](const mcap::MessageView& v) {
    msg::deserialize(v.message.data, m, topic);
    out[from_msg_time(m.header().stamp())] = to_pose(m);
    return true;
  });
  return out;
}

Eigen::Vector3d position(const msg::Pose& p) { return {p.position().x(), p.position().y(), p.position().z()}; }

std::map<TimeNs, Pose> lidar_poses(const std::string& path) {
  return read_poses<msg::LidarPose>(path, topics::kLidarPose, [](const msg::LidarPose& m) {
    const auto& q = m.pose().orientation();
    const Eigen::Matrix3d R = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).toRotationMatrix();
    return Pose{position(m.pose()), std::atan2(R(1, 0), R(0, 0)), m.dropped_scans(), static_cast<int>(m.status())};
  });
}

std::map<TimeNs, Pose> outputs(const std::string& path) {
  return read_poses<msg::LocalizationOutput>(path, topics::kOutput, [](const msg::LocalizationOutput& m) {
    return Pose{position(m.pose()), m.heading()};
  });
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
    scratch_ = std::make_unique<::milepost::test::ScratchDir>("milepost_replay_pipeline");
    dir_ = scratch_->path();
    sim::ClipOptions o;
    o.length_m = 200.0;
    o.out_dir = dir_.string();
    sim::generate_clip_pair(sim::load_scenario(kSrc + "/components/sim/scenarios/highway_1.yaml"), o);
    mapping::MapBuilder builder;
    mapping::add_drive(builder, (dir_ / "mapping.mcap").string(), mapping::DriveMapOptions{});
    mapping::write_map((dir_ / "map").string(), builder.build(), mapping::ManifestInfo{14, mapping::Hemisphere::North, "unknown", {"mapping.mcap"}, {}});
  }
  static void TearDownTestSuite() { scratch_.reset(); }
  static std::string path(const std::string& name) { return (dir_ / name).string(); }
  static std::vector<std::string> offline(const std::string& out) {
    return {kBin + "/milepost-offline", "--input", path("test.mcap"), "--map", path("map"), "--out", out,
            "--localizer-config", kSrc + "/launch_configs/demo/lidar_localizer.yaml", "--eskf-config",
            kSrc + "/launch_configs/eskf.yaml", "--control-ekf-config", kSrc + "/launch_configs/control_ekf.yaml",
            "--set", "eskf.lidar.apply_delay_s=0.05"};  // as launch_configs/replay.yaml runs the ESKF
  }
  static std::unique_ptr<::milepost::test::ScratchDir> scratch_;
  static fs::path dir_;
};
std::unique_ptr<::milepost::test::ScratchDir> ReplayPipelineTest::scratch_;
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

// Once the whole pipeline is OK, its ESKF is moved 1.5 m along the road with its along-road std
// widened by 0.6 m (a restart at that state, as after a fault). The next scans, searched around
// the moved prior, find the road's structure and pull the filter back within 0.2 m, for good
// (0.37 s; 0.50 s with a window that does not follow the prior's std and does not grow at its
// edges, which the re-centring then makes up for); while it is off it does not say OK more than
// 0.5 m from the truth.
TEST_F(ReplayPipelineTest, AnEskfMovedOneAndAHalfMetresAlongTheRoadIsPulledBack) {
  evaluation::OfflineInputs in =
      evaluation::load_offline_configs(kSrc + "/launch_configs/demo/lidar_localizer.yaml", kSrc + "/launch_configs/eskf.yaml",
                                       kSrc + "/launch_configs/control_ekf.yaml", {});
  in.recording = path("test.mcap");
  in.output = path("moved.mcap");
  in.localizer.map_dir = path("map");
  TimeNs ok_since = 0, moved_at = 0;
  in.after_imu = [&](eskf::Eskf& f, const msg::Imu& imu) {
    if (moved_at != 0) return;
    if (f.status().status != msg::STATUS_OK) {
      ok_since = 0;
      return;
    }
    if (ok_since == 0) ok_since = f.time();
    if (to_seconds(f.time() - ok_since) < 1.0) return;
    eskf::NominalState x = f.state();
    eskf::ErrorCovariance P = f.covariance();
    const Eigen::Vector3d along = Eigen::Vector3d(x.R(0, 0), x.R(1, 0), 0.0).normalized();
    x.p += 1.5 * along;
    P.block<3, 3>(eskf::kP, eskf::kP) += 0.6 * 0.6 * along * along.transpose();
    const auto& w = imu.angular_velocity();
    const auto& a = imu.linear_acceleration();
    f.start(f.time(), x, P, Eigen::Vector3d(w.x(), w.y(), w.z()), Eigen::Vector3d(a.x(), a.y(), a.z()));
    moved_at = f.time();
  };
  evaluation::run_offline(in);
  ASSERT_GT(moved_at, 0) << "the filter never was OK for a second";

  std::map<TimeNs, Pose> truth = read_poses<msg::GroundTruth>(path("test.mcap"), topics::kGroundTruth, [](const msg::GroundTruth& m) {
    return Pose{position(m.pose()), 0.0};
  });
  const std::map<TimeNs, Pose> eskf = read_poses<msg::Pva>(path("moved.mcap"), topics::kEskf, [](const msg::Pva& m) {
    const auto& q = m.pose().orientation();
    const Eigen::Matrix3d R = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).toRotationMatrix();
    return Pose{position(m.pose()), std::atan2(R(1, 0), R(0, 0)), 0, static_cast<int>(m.status())};
  });
  TimeNs back_at = 0;
  double worst_after = 0.0, first = 0.0;
  size_t wrong_ok = 0, frames = 0;
  for (const auto& [t, e] : eskf) {
    if (t < moved_at) continue;
    const auto g = truth.find(t);
    if (g == truth.end()) continue;
    const double along = (e.p - g->second.p).head<2>().dot(Eigen::Vector2d(std::cos(e.yaw), std::sin(e.yaw)));
    if (frames++ == 0) first = along;
    wrong_ok += e.status == msg::STATUS_OK && std::abs(along) > 0.5;
    if (back_at == 0 && std::abs(along) < 0.2) back_at = t;
    if (back_at != 0) worst_after = std::max(worst_after, std::abs(along));
  }
  std::printf("moved %.3f m along at %.2f s: back within 0.2 m after %.2f s, worst after that %.3f m, %zu frames\n", first,
              to_seconds(moved_at - eskf.begin()->first), back_at ? to_seconds(back_at - moved_at) : -1.0, worst_after, frames);
  EXPECT_GT(first, 1.3);
  ASSERT_NE(back_at, 0) << "never pulled back within 0.2 m";
  EXPECT_LT(to_seconds(back_at - moved_at), 1.5);
  EXPECT_LT(worst_after, 0.2);
  EXPECT_EQ(wrong_ok, 0u);
  EXPECT_GT(frames, 200u);
}

TEST_F(ReplayPipelineTest, FiveProcessesAgreeWithTheOfflineRunner) {
  if (!fs::exists(path("offline_a.mcap"))) {
    ASSERT_EQ(run(offline(path("offline_a.mcap")), path("offline_a.log")), 0) << read_file(path("offline_a.log"));
  }
  const std::vector<std::string> env = {"MILEPOST_REPLAY_INPUT=" + path("test.mcap"), "MILEPOST_REPLAY_MAP=" + path("map"),
                                        "MILEPOST_REPLAY_OUTPUT=" + path("run.mcap"), "MILEPOST_REPLAY_RATE=1",
                                        "MILEPOST_DOMAIN_ID=" + std::to_string(testing::unique_domain(150))};
  ASSERT_EQ(run({kBin + "/milepost-launch", kSrc + "/launch_configs/replay.yaml"}, path("launch.log"), 300, env), 0)
      << read_file(path("launch.log"));
  const int rc = run({kBin + "/milepost-eval", "--truth", path("test.mcap"), "--estimate", path("run.mcap"), "--from-first-ok"},
                     path("eval_run.log"));
  EXPECT_EQ(rc, 0) << read_file(path("eval_run.log"));

  const auto live = lidar_poses(path("run.mcap"));
  const auto off = lidar_poses(path("offline_a.mcap"));
  ASSERT_GT(live.size(), 20u);
  // The replay is paced (each scan's pose is out before the recording plays on past 50 ms after
  // it) and the ESKF applies each pose 50 ms after its stamp: the five processes see the inputs
  // the offline runner sees, in the same order, so they compute the same numbers.
  EXPECT_EQ(live.size(), off.size()) << "every scan has its pose, live and offline";
  EXPECT_EQ(live.rbegin()->second.dropped_scans, 0u) << "a paced replay drops no scan";
  std::vector<double> d_m;
  double worst_deg = 0.0;
  for (const auto& [t, p] : live) {
    auto it = off.find(t);
    ASSERT_NE(it, off.end()) << "scan " << t << " has no offline pose";
    EXPECT_EQ(p.status, it->second.status) << "scan " << t;
    if (!p.p.allFinite() || !it->second.p.allFinite()) {  // not localized (no prior yet): both
      EXPECT_EQ(p.p.allFinite(), it->second.p.allFinite()) << "scan " << t;
      continue;
    }
    d_m.push_back((p.p - it->second.p).head<2>().norm());
    worst_deg = std::max(worst_deg, std::abs(std::remainder(p.yaw - it->second.yaw, 2 * M_PI)) * 180.0 / M_PI);
  }
  ASSERT_GT(d_m.size(), 20u);
  const double worst = *std::max_element(d_m.begin(), d_m.end());
  std::printf("lidar poses, %zu scans compared: max %.3g m, yaw max %.3g deg\n", d_m.size(), worst, worst_deg);

  const auto live_out = outputs(path("run.mcap")), off_out = outputs(path("offline_a.mcap"));
  std::vector<double> o_m;
  double o_deg = 0.0;
  for (const auto& [t, p] : live_out) {
    auto it = off_out.find(t);
    if (it == off_out.end()) continue;
    o_m.push_back((p.p - it->second.p).head<2>().norm());
    o_deg = std::max(o_deg, std::abs(std::remainder(p.yaw - it->second.yaw, 2 * M_PI)) * 180.0 / M_PI);
  }
  ASSERT_GT(o_m.size(), live_out.size() * 9 / 10) << "the outputs have their offline counterparts";
  const double o_worst = *std::max_element(o_m.begin(), o_m.end());
  std::printf("outputs, %zu samples compared: max %.3g m, heading max %.3g deg\n", o_m.size(), o_worst, o_deg);
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(worst_deg, 0.01);
  EXPECT_LT(o_worst, 0.01);
  EXPECT_LT(o_deg, 0.01);
}

}  // namespace
}  // namespace milepost
