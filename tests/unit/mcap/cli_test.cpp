// The milepost-mcap executable: what it prints and its exit codes.
#include <gtest/gtest.h>

#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/mcap/writer.hpp"
#include "test_support.hpp"
#include "tool_run.hpp"

namespace milepost::mcap {
namespace {

using test_tools::ToolRun;
ToolRun run_tool(const std::string& args) { return test_tools::run_tool("milepost-mcap", args); }

const auto q = test_tools::quoted;

TEST(McapCli, InfoPrintsChannelsAndMessageCount) {
  const auto file = test::data_dir() / "conformance" / "TenMessages" / "TenMessages-ch-chx-mx-rch-rsh-st-sum.mcap";
  const ToolRun r = run_tool("info " + q(file));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("messages:    10"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(1) example"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("10 msgs"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Example [c]"), std::string::npos) << r.out;
}

TEST(McapCli, InfoOnARosbagShowsCompressionAndRates) {
  const ToolRun r = run_tool("info " + q(test::data_dir() / "rosbag2" / "talker.mcap"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("profile:     ros2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("zstd: [1/1 chunks]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("/topic"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Hz)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("std_msgs/msg/String [ros2msg]"), std::string::npos) << r.out;
}

TEST(McapCli, CatPrintsOneLinePerSelectedMessage) {
  const auto talker = q(test::data_dir() / "rosbag2" / "talker.mcap");
  const ToolRun all = run_tool("cat " + talker);
  ASSERT_EQ(all.code, 0) << all.out;
  EXPECT_EQ(std::count(all.out.begin(), all.out.end(), '\n'), 20);
  const ToolRun json = run_tool("cat " + talker + " --topics /topic --json --start 1585866236 --end 1585866237.5");
  ASSERT_EQ(json.code, 0) << json.out;
  EXPECT_EQ(std::count(json.out.begin(), json.out.end(), '\n'), 3) << json.out;
  EXPECT_NE(json.out.find("\"topic\":\"/topic\""), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"preview_hex\":\"00 01 00 00"), std::string::npos) << json.out;
}

TEST(McapCli, FilterKeepsOnlyTheChosenTopics) {
  test::ScratchDir dir;
  const auto out = dir / "filtered.mcap";
  const ToolRun r = run_tool("filter " + q(test::data_dir() / "rosbag2" / "talker.mcap") + " -o " + q(out) +
                    " --topics /topic --compression lz4");
  ASSERT_EQ(r.code, 0) << r.out;
  IndexedReader back(out.string());
  ASSERT_EQ(back.channels().size(), 1u);
  EXPECT_EQ(back.channels().begin()->second.topic, "/topic");
  EXPECT_EQ(back.read_messages().size(), 10u);
  for (const auto& ci : back.chunk_indexes()) EXPECT_EQ(ci.compression, "lz4");
}

TEST(McapCli, BadFileExitsOneNamingTheOffset) {
  test::ScratchDir dir;
  const Bytes talker = test::read_file(test::data_dir() / "rosbag2" / "talker.mcap");
  test::write_file(dir / "cut.mcap", Bytes(talker.begin(), talker.begin() + 1000));
  for (const char* cmd : {"info", "cat"}) {
    const ToolRun r = run_tool(std::string(cmd) + " " + q(dir / "cut.mcap"));
    EXPECT_EQ(r.code, 1) << r.out;
    EXPECT_NE(r.out.find("truncated Chunk record at offset 45"), std::string::npos) << r.out;
  }
  const ToolRun missing = run_tool("info " + q(dir / "nope.mcap"));
  EXPECT_EQ(missing.code, 1) << missing.out;
}

TEST(McapCli, RecoverSalvagesATruncatedFile) {
  test::ScratchDir dir;
  {
    WriterOptions o;
    o.chunk_size = 200;
    Writer w((dir / "full.mcap").string(), o);
    const uint16_t ch = w.add_channel(0, "/x", "raw");
    for (uint32_t i = 0; i < 100; ++i) w.write(Message{ch, i, i, i, Bytes(30, 1)});
    w.close();
  }
  const Bytes full = test::read_file(dir / "full.mcap");
  test::write_file(dir / "cut.mcap", Bytes(full.begin(), full.begin() + static_cast<long>(full.size() / 2)));
  const ToolRun r = run_tool("recover " + q(dir / "cut.mcap") + " -o " + q(dir / "out.mcap"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("lost "), std::string::npos) << r.out;
  const auto n = IndexedReader((dir / "out.mcap").string()).read_messages().size();
  EXPECT_GT(n, 20u);
  EXPECT_LT(n, 100u);
}

TEST(McapCli, BadUsageExitsTwo) {
  EXPECT_EQ(run_tool("").code, 2);
  EXPECT_EQ(run_tool("frobnicate x").code, 2);
  EXPECT_EQ(run_tool("info").code, 2);
  EXPECT_EQ(run_tool("filter in.mcap").code, 2);  // no -o
  EXPECT_EQ(run_tool("cat x.mcap --start yesterday").code, 2);
  EXPECT_EQ(run_tool("filter in.mcap -o out.mcap --compression brotli").code, 2);
  for (const char* cmd : {"--help", "info --help", "cat --help", "filter --help", "recover --help"}) {
    const ToolRun r = run_tool(cmd);
    EXPECT_EQ(r.code, 0) << cmd;
    EXPECT_NE(r.out.find("usage"), std::string::npos) << cmd << ": " << r.out;
  }
}

}  // namespace
}  // namespace milepost::mcap
