// Separate publisher and subscriber processes on a domain of their own exchange every topic type
// (checked field by field on the receiving side), including a 2.2 MB point cloud; both exit
// cleanly and leave no shared-memory files behind; SIGTERM stops a node cleanly too.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <iterator>

#include "process_util.hpp"

namespace milepost::testing {
namespace {

const std::string kBin = MILEPOST_BIN_DIR;

std::set<std::string> new_files(const std::set<std::string>& before) {
  std::set<std::string> after = shm_files(), out;
  std::set_difference(after.begin(), after.end(), before.begin(), before.end(),
                      std::inserter(out, out.begin()));
  return out;
}

TEST(MultiProcess, EveryTypeCrossesProcessesFieldByField) {
  const auto before = shm_files();
  const std::string domain = "MILEPOST_DOMAIN_ID=" + std::to_string(unique_domain(100));
  const std::string sub_log = ::testing::TempDir() + "exchange_sub.log";
  const std::string pub_log = ::testing::TempDir() + "exchange_pub.log";
  pid_t sub = spawn({kBin + "/milepost-test-exchange", "--role", "subscriber", "--messages", "5",
                     "--cloud-points", "100000", "--timeout", "60"},
                    {domain}, sub_log);
  pid_t pub = spawn({kBin + "/milepost-test-exchange", "--role", "publisher", "--messages", "5",
                     "--cloud-points", "100000", "--timeout", "60"},
                    {domain}, pub_log);
  ASSERT_GT(sub, 0);
  ASSERT_GT(pub, 0);
  const int pub_rc = wait_exit(pub, std::chrono::seconds(90));
  const int sub_rc = wait_exit(sub, std::chrono::seconds(90));
  EXPECT_EQ(pub_rc, 0) << read_file(pub_log);
  EXPECT_EQ(sub_rc, 0) << read_file(sub_log);
  const std::string report = read_file(sub_log);
  for (const char* type : {"PointCloud", "Imu", "GnssFix", "VehicleCommand", "LidarPose", "Pva",
                           "LocalizationOutput", "GroundTruth", "Diagnostics"}) {
    EXPECT_NE(report.find(std::string("/test/") + type + ": 5 equal, 0 different"), std::string::npos)
        << type << "\n" << report;
  }
  EXPECT_TRUE(new_files(before).empty()) << "shared-memory files left: " << *new_files(before).begin();
}

TEST(MultiProcess, SigtermStopsANodeCleanly) {
  const auto before = shm_files();
  const std::string domain = "MILEPOST_DOMAIN_ID=" + std::to_string(unique_domain(150));
  const std::string log = ::testing::TempDir() + "demo_node_sigterm.log";
  pid_t node = spawn({kBin + "/milepost-demo-node", "--set", "publish=[/sensors/imu]", "--set",
                      "subscribe=[/sensors/imu]"},
                     {domain}, log);
  ASSERT_GT(node, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(node, SIGTERM);
  EXPECT_EQ(wait_exit(node, std::chrono::seconds(10)), 0) << read_file(log);
  EXPECT_NE(read_file(log).find("stopping"), std::string::npos) << read_file(log);
  const auto left = new_files(before);
  EXPECT_TRUE(left.empty()) << "shared-memory files left: " << (left.empty() ? "" : *left.begin());
}

}  // namespace
}  // namespace milepost::testing
