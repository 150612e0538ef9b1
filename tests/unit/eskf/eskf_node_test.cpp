// milepost-eskf as a process: fed a simulated drive over DDS, it starts from the LiDAR poses,
// publishes one Pva per IMU sample, tracks the truth, and stops cleanly on SIGTERM; bad
// configuration exits 2.
#include <gtest/gtest.h>

#include <signal.h>

#include <map>

#include "eskf_test_drive.hpp"
#include "milepost/common/node.hpp"
#include "milepost/common/topics.hpp"
#include "process_util.hpp"
#include "scratch_dir.hpp"

namespace milepost::eskf {
namespace {

using namespace milepost::eskf::testing;
const std::string kBin = MILEPOST_BIN_DIR;

TEST(EskfNode, HelpAndBadConfigExitCodes) {
  const test::ScratchDir dir("milepost_eskf_node_test");
  const std::string log = dir.file("help.log");
  EXPECT_EQ(milepost::testing::wait_exit(milepost::testing::spawn({kBin + "/milepost-eskf", "--help"}, {}, log),
                                         std::chrono::seconds(20)),
            0);
  EXPECT_NE(milepost::testing::read_file(log).find("lidar.gate_probability"), std::string::npos);
  EXPECT_EQ(milepost::testing::wait_exit(
                milepost::testing::spawn({kBin + "/milepost-eskf", "--set", "status.lost_after_s=-1"}, {}, log),
                std::chrono::seconds(20)),
            2);
  EXPECT_NE(milepost::testing::read_file(log).find("status.lost_after_s"), std::string::npos);
}

TEST(EskfNode, TracksASimulatedDriveFedOverDds) {
  const int domain = milepost::testing::unique_domain(180);
  const test::ScratchDir dir("milepost_eskf_node_test");
  const std::string log_file = dir.file("node.log");
  const pid_t child = milepost::testing::spawn({kBin + "/milepost-eskf", "--domain", std::to_string(domain)}, {}, log_file);
  ASSERT_GT(child, 0);

  const sim::DriveLog log = drive(4.0);
  const sim::ImuSpec imu;
  // Poses as the localizer makes them: part of the along-road error persists from scan to scan
  // (the default configuration models it; independent 5 cm errors would be a different sensor).
  PoseNoise noise;
  noise.xy_std = 0.03;
  noise.along_persistent_std = 0.04;
  const Stream s = make_stream(log, imu, 21, 0.05, 0.08, 1e9, noise);
  NodeOptions options;
  options.domain_id = domain;
  options.heartbeat = false;
  Node node("eskf_node_test", options);
  auto pub_imu = node.advertise<msg::Imu>(topics::kImu, find_topic(topics::kImu)->qos);
  auto pub_pose = node.advertise<msg::LidarPose>(topics::kLidarPose, find_topic(topics::kLidarPose)->qos);
  std::vector<msg::Pva> received;
  auto sub = node.subscribe<msg::Pva>(topics::kEskf, find_topic(topics::kEskf)->qos,
                                      [&](const msg::Pva& p) { received.push_back(p); }, 1000);
  msg::Diagnostics diagnostics;
  auto sub_diag = node.subscribe<msg::Diagnostics>(topics::kDiagnostics, find_topic(topics::kDiagnostics)->qos,
                                                   [&](const msg::Diagnostics& d) {
                                                     if (d.component_name() == "eskf") diagnostics = d;
                                                   });
  ASSERT_TRUE(pub_imu->wait_for_subscribers(1, std::chrono::seconds(20)));
  ASSERT_TRUE(pub_pose->wait_for_subscribers(1, std::chrono::seconds(20)));
  ASSERT_TRUE(node.executor().run_until([&] { return sub->matched() > 0; }, std::chrono::seconds(20)));
  // Matched on this side does not yet mean matched on the node's: its first heartbeat comes
  // after its readers exist; a little more lets its side of discovery finish.
  ASSERT_TRUE(node.executor().run_until([&] { return !diagnostics.component_name().empty(); }, std::chrono::seconds(20)));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));

  size_t imu_sent = 0;
  for (const Event& e : s.events) {
    if (e.is_imu) {
      pub_imu->publish(e.imu);
      ++imu_sent;
    } else {
      pub_pose->publish(e.pose);
    }
    // Paced so the best-effort IMU stream never outruns the node.
    std::this_thread::sleep_for(std::chrono::microseconds(1500));
    node.executor().run_ready();
  }
  const TimeNs last_imu = s.imu.back().t;
  node.executor().run_until(
      [&] { return !received.empty() && from_msg_time(received.back().header().stamp()) == last_imu; },
      std::chrono::seconds(10));
  // The next heartbeat carries the counters of the whole drive.
  const uint32_t heartbeats = static_cast<uint32_t>(diagnostics.header().seq());
  node.executor().run_until([&] { return diagnostics.header().seq() > heartbeats + 1; }, std::chrono::seconds(5));
  std::map<std::string, int64_t> counters;
  for (const auto& c : diagnostics.counters()) counters[c.key()] = c.value();
  kill(child, SIGTERM);
  EXPECT_EQ(milepost::testing::wait_exit(child, std::chrono::seconds(20)), 0) << milepost::testing::read_file(log_file);

  ASSERT_FALSE(received.empty()) << milepost::testing::read_file(log_file);
  // Started from the second pose (~0.2 s in), then one output per IMU sample.
  const double span = to_seconds(from_msg_time(received.back().header().stamp()) - from_msg_time(received.front().header().stamp()));
  std::printf("%zu outputs over %.2f s for %zu IMU samples sent\n", received.size(), span, imu_sent);
  std::string all;
  for (const auto& [k, v] : counters) all += k + "=" + std::to_string(v) + " ";
  EXPECT_GT(received.size(), imu_sent - 40) << all;
  const msg::Pva& last = received.back();
  EXPECT_EQ(from_msg_time(last.header().stamp()), last_imu);
  const sim::TruthState truth = sim::interpolate(log.truth, last_imu);
  const Eigen::Vector3d p(last.pose().position().x(), last.pose().position().y(), last.pose().position().z());
  EXPECT_LT((p - truth.position).head<2>().norm(), 0.1);
  EXPECT_EQ(last.status(), msg::STATUS_OK);
  EXPECT_GT(last.lidar_updates_accepted(), 30u);
  EXPECT_EQ(last.lidar_updates_rejected(), 0u);
}

}  // namespace
}  // namespace milepost::eskf
