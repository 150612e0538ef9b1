// Real node and tool processes: configuration errors exit 2 naming file, line and key; the
// /diagnostics heartbeat carries a node's counters; milepost-topic lists, echoes and measures
// topics of a running graph.
#include <gtest/gtest.h>
#include <signal.h>

#include <cstdio>
#include <fstream>

#include "milepost/common/node.hpp"
#include "process_util.hpp"
#include "scratch_dir.hpp"

namespace milepost::testing {
namespace {

const std::string kBin = MILEPOST_BIN_DIR;

// Runs a command to completion; returns exit code and fills `output` (stdout + stderr).
int run(const std::vector<std::string>& argv, const std::vector<std::string>& env, std::string& output,
        std::chrono::seconds timeout = std::chrono::seconds(30)) {
  static const ::milepost::test::ScratchDir dir("milepost_node_tools");  // removed at exit
  static int n = 0;
  const std::string log = dir.file(std::to_string(n++) + ".log");
  pid_t pid = spawn(argv, env, log);
  const int rc = wait_exit(pid, timeout);
  output = read_file(log);
  return rc;
}

TEST(NodeConfig, OutOfRangeOverrideExitsTwoNamingTheKey) {
  std::string out;
  EXPECT_EQ(run({kBin + "/milepost-demo-node", "--set", "speed_mps=100"}, {}, out), 2);
  EXPECT_NE(out.find("speed_mps"), std::string::npos) << out;
  EXPECT_NE(out.find("allowed 0 .. 50"), std::string::npos) << out;
}

TEST(NodeConfig, UnknownKeyInFileExitsTwoNamingFileAndLine) {
  const std::string path = ::testing::TempDir() + "bad_demo.yaml";
  std::ofstream(path) << "publish: [/sensors/imu]\nspeed: 3\n";
  std::string out;
  EXPECT_EQ(run({kBin + "/milepost-demo-node", "--config", path}, {}, out), 2);
  EXPECT_NE(out.find(path + ":2"), std::string::npos) << out;
  EXPECT_NE(out.find("key 'speed'"), std::string::npos) << out;
}

TEST(NodeConfig, WrongTypeAndUnknownTopicExitTwo) {
  std::string out;
  EXPECT_EQ(run({kBin + "/milepost-demo-node", "--set", "cloud_points=lots"}, {}, out), 2);
  EXPECT_NE(out.find("must be an integer"), std::string::npos) << out;
  EXPECT_EQ(run({kBin + "/milepost-demo-node", "--set", "publish=[/nope]"}, {}, out), 2);
  EXPECT_NE(out.find("not a topic of the contract"), std::string::npos) << out;
  EXPECT_EQ(run({kBin + "/milepost-demo-node"}, {"MILEPOST_DOMAIN_ID=999"}, out), 2);
  EXPECT_NE(out.find("MILEPOST_DOMAIN_ID"), std::string::npos) << out;
}

TEST(NodeConfig, HelpListsEveryConfigurationKey) {
  std::string out;
  EXPECT_EQ(run({kBin + "/milepost-demo-node", "--help"}, {}, out), 0);
  for (const char* key : {"publish = []", "speed_mps = 25", "cloud_points = 30000", "--config FILE", "MILEPOST_DOMAIN_ID"}) {
    EXPECT_NE(out.find(key), std::string::npos) << key << "\n" << out;
  }
}

class RunningGraph : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = unique_domain(60);
    env_ = {"MILEPOST_DOMAIN_ID=" + std::to_string(domain_)};
    node_ = spawn({kBin + "/milepost-demo-node", "--name", "hb_test", "--set",
                   "publish=[/sensors/imu, /localization/eskf]", "--set", "cloud_points=1000"},
                  env_, ::testing::TempDir() + "running_graph.log");
    ASSERT_GT(node_, 0);
  }
  void TearDown() override {
    kill(node_, SIGTERM);
    EXPECT_EQ(wait_exit(node_, std::chrono::seconds(10)), 0);
  }
  int domain_ = 0;
  std::vector<std::string> env_;
  pid_t node_ = -1;
};

TEST_F(RunningGraph, HeartbeatCarriesComponentAndCounters) {
  NodeOptions o;
  o.domain_id = domain_;
  o.heartbeat = false;
  Node node("heartbeat_reader", o);
  bool seen = false;
  int64_t sent = 0;
  node.subscribe<msg::Diagnostics>("/diagnostics", QosPreset::State, [&](const msg::Diagnostics& d) {
    if (d.component_name() != "hb_test") return;
    for (const auto& c : d.counters()) {
      if (c.key() == "/sensors/imu sent") sent = c.value();
    }
    seen = sent > 0;
    EXPECT_EQ(d.level(), msg::DIAG_OK);
    EXPECT_GT(d.pid(), 0u);
  });
  EXPECT_TRUE(node.executor().run_until([&] { return seen; }, std::chrono::seconds(10)));
  EXPECT_GT(sent, 0);
}

TEST_F(RunningGraph, TopicListEchoAndHz) {
  std::string out;
  ASSERT_EQ(run({kBin + "/milepost-topic", "list", "--verbose", "--duration", "2"}, env_, out), 0) << out;
  EXPECT_NE(out.find("/sensors/imu [milepost::msg::Imu]"), std::string::npos) << out;
  EXPECT_NE(out.find("/localization/eskf [milepost::msg::Pva]"), std::string::npos) << out;
  EXPECT_NE(out.find("/diagnostics"), std::string::npos) << out;

  ASSERT_EQ(run({kBin + "/milepost-topic", "echo", "/localization/eskf", "--once"}, env_, out), 0) << out;
  EXPECT_NE(out.find("header:"), std::string::npos) << out;
  EXPECT_NE(out.find("frame_id: utm"), std::string::npos) << out;
  EXPECT_NE(out.find("status: STATUS_OK"), std::string::npos) << out;
  EXPECT_NE(out.find("covariance:"), std::string::npos) << out;

  ASSERT_EQ(run({kBin + "/milepost-topic", "echo", "/sensors/imu", "--count", "2", "--json"}, env_, out), 0) << out;
  EXPECT_NE(out.find("\"linear_acceleration\""), std::string::npos) << out;

  EXPECT_EQ(run({kBin + "/milepost-topic", "hz", "/sensors/imu", "--duration", "5", "--min-rate", "50"}, env_, out), 0)
      << out;
  EXPECT_NE(out.find("/sensors/imu: average rate"), std::string::npos) << out;
  // A rate floor the topic cannot meet fails.
  EXPECT_EQ(run({kBin + "/milepost-topic", "hz", "/sensors/imu", "--duration", "2", "--min-rate", "1000"}, env_, out), 1)
      << out;
  // As long as hz's window: a fresh reader's discovery can take most of 2 s on a loaded machine.
  EXPECT_EQ(run({kBin + "/milepost-topic", "bw", "/sensors/imu", "--duration", "5"}, env_, out), 0) << out;
  EXPECT_NE(out.find("MB/s"), std::string::npos) << out;
}

TEST(TopicTool, BadCommandExitsTwo) {
  std::string out;
  EXPECT_EQ(run({kBin + "/milepost-topic", "frobnicate"}, {}, out), 2);
  EXPECT_NE(out.find("unknown command"), std::string::npos) << out;
  EXPECT_EQ(run({kBin + "/milepost-topic", "contract"}, {}, out), 0);
  EXPECT_NE(out.find("/sensors/lidar/points"), std::string::npos);
}

TEST(Compose, ComposeFileIsValid) {
  if (system("command -v docker-compose > /dev/null 2>&1") != 0) {
    GTEST_FAIL() << "docker-compose is missing: run docker/install-deps.sh";
  }
  const std::string cmd = "docker-compose -f " + std::string(MILEPOST_SOURCE_DIR) + "/docker/compose.yaml config -q";
  EXPECT_EQ(system(cmd.c_str()), 0);
}

}  // namespace
}  // namespace milepost::testing
