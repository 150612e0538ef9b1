// The recorder's writing path and the replayer's reading path, without DDS: schemas, channel
// metadata, splitting by size and duration, and what a replay selection delivers.
#include <gtest/gtest.h>

#include <cstdio>

#include <milepost/msg/serialization.hpp>

#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/record/recording.hpp"
#include "milepost/record/replay.hpp"

namespace milepost::record {
namespace {

std::vector<uint8_t> serialized_imu(uint64_t seq) {
  msg::Imu m;
  m.header().seq(seq);
  m.linear_acceleration().z(9.81 + seq);
  return msg::serialize(m);
}

IncomingSample sample(const std::string& topic, uint64_t t_ns, uint64_t seq) {
  IncomingSample s;
  s.topic = topic;
  s.type = "milepost::msg::Imu";
  s.qos = QosSpec{false, false, 5};
  s.log_time = t_ns;
  s.publish_time = t_ns - 1000;
  s.data = serialized_imu(seq);
  return s;
}

std::string temp(const std::string& name) { return ::testing::TempDir() + name; }

TEST(RecordingWriter, WritesOmgidlSchemaCdrChannelsAndQosMetadata) {
  const std::string out = temp("rec_schema.mcap");
  {
    RecordingOptions o;
    o.output = out;
    RecordingWriter w(o);
    for (uint64_t i = 0; i < 20; ++i) ASSERT_TRUE(w.push(sample("/sensors/imu", 1000000000ULL + i * 10000000ULL, i)));
    w.close();
    EXPECT_EQ(w.stats().at("/sensors/imu").messages, 20u);
    EXPECT_TRUE(w.error().empty());
  }
  mcap::IndexedReader r(out);
  ASSERT_EQ(r.channels().size(), 1u);
  const auto& ch = r.channels().begin()->second;
  EXPECT_EQ(ch.topic, "/sensors/imu");
  EXPECT_EQ(ch.message_encoding, "cdr");
  const auto& schema = r.schemas().at(ch.schema_id);
  EXPECT_EQ(schema.name, "milepost::msg::Imu");
  EXPECT_EQ(schema.encoding, "omgidl");
  const std::string text(schema.data.begin(), schema.data.end());
  EXPECT_NE(text.find("struct Imu"), std::string::npos);
  EXPECT_NE(text.find("struct Header"), std::string::npos);
  std::string type;
  QosSpec qos;
  ASSERT_TRUE(parse_channel_metadata(ch.metadata, type, qos));
  EXPECT_EQ(type, "milepost::msg::Imu");
  EXPECT_FALSE(qos.reliable);
  const auto messages = r.read_messages();
  ASSERT_EQ(messages.size(), 20u);
  EXPECT_EQ(messages[3].data, serialized_imu(3));
  EXPECT_EQ(messages[3].sequence, 3u);
  EXPECT_EQ(messages[3].publish_time, messages[3].log_time - 1000);
}

TEST(RecordingWriter, UnknownTypesAreSchemalessWithTheirDdsType) {
  const std::string out = temp("rec_unknown.mcap");
  {
    RecordingOptions o;
    o.output = out;
    RecordingWriter w(o);
    IncomingSample s = sample("/chatter", 5, 0);
    s.type = "std_msgs::msg::dds_::String_";
    w.push(s);
    w.close();
  }
  mcap::IndexedReader r(out);
  const auto& ch = r.channels().begin()->second;
  EXPECT_EQ(ch.schema_id, 0);
  EXPECT_EQ(dds_type_of(ch, nullptr), "std_msgs::msg::dds_::String_");
}

TEST(RecordingWriter, SplitsByDurationIntoValidFiles) {
  const std::string out = temp("rec_split.mcap");
  RecordingOptions o;
  o.output = out;
  o.split_duration_ns = 1000000000ULL;
  RecordingWriter w(o);
  for (uint64_t i = 0; i < 350; ++i) w.push(sample("/sensors/imu", 1000000000ULL + i * 10000000ULL, i));
  w.close();
  const auto files = w.files();
  ASSERT_EQ(files.size(), 4u);  // 3.5 s in 1 s files
  EXPECT_EQ(files[0], temp("rec_split_0000.mcap"));
  uint64_t total = 0;
  uint32_t next_sequence = 0;
  for (const auto& f : files) {
    mcap::IndexedReader r(f);
    for (const auto& m : r.read_messages()) {
      EXPECT_EQ(m.sequence, next_sequence++) << "sequences continue across files";
      ++total;
    }
  }
  EXPECT_EQ(total, 350u);
}

TEST(RecordingWriter, SplitsBySize) {
  const std::string out = temp("rec_size.mcap");
  RecordingOptions o;
  o.output = out;
  o.compression = mcap::Compression::None;
  o.chunk_size = 4096;
  o.split_size_bytes = 20000;
  RecordingWriter w(o);
  for (uint64_t i = 0; i < 400; ++i) w.push(sample("/sensors/imu", 1000 + i, i));
  w.close();
  EXPECT_GE(w.files().size(), 3u);
  uint64_t total = 0;
  for (const auto& f : w.files()) total += mcap::IndexedReader(f).read_messages().size();
  EXPECT_EQ(total, 400u);
}

TEST(RecordingWriter, FullQueueDropsAndCounts) {
  RecordingOptions o;
  o.output = temp("rec_queue.mcap");
  o.queue_limit_bytes = 1;  // nothing fits
  RecordingWriter w(o);
  EXPECT_FALSE(w.push(sample("/sensors/imu", 1, 0)));
  w.close();
  EXPECT_EQ(w.dropped(), 1u);
}

class ReplaySelectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // One file per test: ctest runs the cases of this fixture as parallel processes.
    file_ = temp(std::string("replay_sel_") + ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".mcap");
    RecordingOptions o;
    o.output = file_;
    RecordingWriter w(o);
    // 2 s of /a at 100 Hz and /b at 10 Hz, starting at t = 10 s.
    for (uint64_t i = 0; i < 200; ++i) {
      w.push(sample("/a", 10000000000ULL + i * 10000000ULL, i));
      if (i % 10 == 0) w.push(sample("/b", 10000000000ULL + i * 10000000ULL + 1, i));
    }
    w.close();
  }
  std::vector<std::pair<std::string, uint64_t>> play(ReplaySelection sel) {
    ReplaySource src({file_}, sel);
    std::vector<std::pair<std::string, uint64_t>> out;
    src.for_each([&](size_t topic, const mcap::Message& m) {
      out.emplace_back(src.topics()[topic].topic, m.log_time);
      return true;
    });
    return out;
  }
  std::string file_;
};

TEST_F(ReplaySelectionTest, EverythingInLogTimeOrder) {
  const auto all = play({});
  ASSERT_EQ(all.size(), 220u);
  for (size_t i = 1; i < all.size(); ++i) EXPECT_LE(all[i - 1].second, all[i].second);
}

TEST_F(ReplaySelectionTest, TopicFilterAndRemap) {
  ReplaySelection sel;
  sel.topics = {"/b"};
  sel.remap = {{"/b", "/replayed/b"}};
  const auto out = play(sel);
  ASSERT_EQ(out.size(), 20u);
  EXPECT_EQ(out.front().first, "/replayed/b");
}

TEST_F(ReplaySelectionTest, StartOffsetAndDuration) {
  ReplaySelection sel;
  sel.start_offset_s = 0.5;
  sel.duration_s = 1.0;
  const auto out = play(sel);
  ASSERT_FALSE(out.empty());
  EXPECT_GE(out.front().second, 10500000000ULL);
  EXPECT_LT(out.back().second, 11500000000ULL);
  EXPECT_EQ(out.size(), 110u);  // 100 of /a and 10 of /b
}

TEST_F(ReplaySelectionTest, ReliableOverrideAndRecordedQos) {
  EXPECT_FALSE(ReplaySource({file_}, {}).topics()[0].qos.reliable);
  ReplaySelection sel;
  sel.force_reliable = true;
  EXPECT_TRUE(ReplaySource({file_}, sel).topics()[0].qos.reliable);
}

// The replayer's pacing matches answers to scans by header stamp, from the bytes alone.
TEST(Replay, HeaderStampIsReadFromAnyMessagesBytes) {
  msg::LidarPose pose;
  pose.header().stamp().sec(1700604801);
  pose.header().stamp().nanosec(100000000);
  pose.header().frame_id("utm");
  EXPECT_EQ(header_stamp_of(msg::serialize(pose)), std::optional<int64_t>(1700604801100000000LL));
  msg::PointCloud cloud;
  cloud.header().stamp().sec(-2);
  cloud.header().stamp().nanosec(5);
  EXPECT_EQ(header_stamp_of(msg::serialize(cloud)), std::optional<int64_t>(-1999999995LL));
  // Big-endian CDR, written by hand: encapsulation 00 00, sec 1, nanosec 2.
  const std::vector<uint8_t> be = {0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 2};
  EXPECT_EQ(header_stamp_of(be), std::optional<int64_t>(1000000002LL));
  EXPECT_FALSE(header_stamp_of({0, 1, 0, 0, 1, 0}).has_value()) << "too short";
  EXPECT_FALSE(header_stamp_of({0, 7, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}).has_value()) << "not XCDR1";
  const std::vector<uint8_t> bad_ns = {0, 1, 0, 0, 0, 0, 0, 0, 0xff, 0xff, 0xff, 0xff};
  EXPECT_FALSE(header_stamp_of(bad_ns).has_value()) << "nanoseconds beyond a second";
}

TEST(Replay, RemapSyntaxAndRos2TypeNames) {
  EXPECT_EQ(parse_remap("/a:=/b"), (std::pair<std::string, std::string>{"/a", "/b"}));
  EXPECT_THROW(parse_remap("/a=/b"), std::invalid_argument);
  EXPECT_THROW(parse_remap(":=/b"), std::invalid_argument);
  mcap::Channel ch;
  mcap::Schema schema;
  schema.name = "sensor_msgs/msg/Imu";
  schema.encoding = "ros2msg";
  EXPECT_EQ(dds_type_of(ch, &schema), "sensor_msgs::msg::dds_::Imu_");
  schema.name = "milepost::msg::Pva";
  schema.encoding = "omgidl";
  EXPECT_EQ(dds_type_of(ch, &schema), "milepost::msg::Pva");
}

}  // namespace
}  // namespace milepost::record
