// Recordings written by ROS 2's rosbag2 open with the indexed reader, and agree with the bag
// metadata rosbag2 wrote for them (parsed with yaml-cpp).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstring>

#include "milepost/mcap/indexed_reader.hpp"
#include "test_support.hpp"

namespace milepost::mcap {
namespace {

struct TopicInfo {
  std::string type, serialization;
  uint64_t count = 0;
  bool operator==(const TopicInfo& o) const {
    return type == o.type && serialization == o.serialization && count == o.count;
  }
};

struct BagInfo {
  std::map<std::string, TopicInfo> topics;
  uint64_t message_count = 0, start = 0, duration = 0;
};

BagInfo from_yaml(const YAML::Node& root) {
  const YAML::Node info = root["rosbag2_bagfile_information"] ? root["rosbag2_bagfile_information"] : root;
  BagInfo b;
  b.message_count = info["message_count"].as<uint64_t>();
  b.start = info["starting_time"]["nanoseconds_since_epoch"].as<uint64_t>();
  b.duration = info["duration"]["nanoseconds"].as<uint64_t>();
  for (const auto& t : info["topics_with_message_count"]) {
    const auto& m = t["topic_metadata"];
    b.topics[m["name"].as<std::string>()] = {m["type"].as<std::string>(), m["serialization_format"].as<std::string>(),
                                             t["message_count"].as<uint64_t>()};
  }
  return b;
}

// What the MCAP file itself says: channels, schema names, counted messages, time range.
BagInfo from_mcap(IndexedReader& r) {
  BagInfo b;
  for (const auto& [id, ch] : r.channels()) {
    b.topics[ch.topic] = {r.schemas().at(ch.schema_id).name, ch.message_encoding, 0};
  }
  Timestamp first = UINT64_MAX, last = 0;
  r.read_messages({}, [&](const MessageView& v) {
    ++b.topics[v.channel.topic].count;
    ++b.message_count;
    first = std::min(first, v.message.log_time);
    last = std::max(last, v.message.log_time);
    return true;
  });
  b.start = first;
  b.duration = last - first;
  return b;
}

void expect_matches(const BagInfo& got, const BagInfo& want) {
  EXPECT_EQ(got.message_count, want.message_count);
  EXPECT_EQ(got.start, want.start);
  EXPECT_EQ(got.duration, want.duration);
  ASSERT_EQ(got.topics.size(), want.topics.size());
  for (const auto& [name, t] : want.topics) {
    ASSERT_EQ(got.topics.count(name), 1u) << name;
    const TopicInfo& g = got.topics.at(name);
    EXPECT_EQ(g.type, t.type) << name;
    EXPECT_EQ(g.serialization, t.serialization) << name;
    EXPECT_EQ(g.count, t.count) << name;
  }
}

std::filesystem::path bag(const std::string& name) { return test::data_dir() / "rosbag2" / name; }

TEST(McapRosbag2, CdrTestBagMatchesItsMetadataYaml) {
  IndexedReader r(bag("cdr_test_0.mcap").string());
  EXPECT_TRUE(r.used_summary());
  EXPECT_EQ(r.header().profile, "ros2");
  const BagInfo want = from_yaml(YAML::LoadFile(bag("cdr_test_metadata.yaml").string()));
  expect_matches(from_mcap(r), want);
  EXPECT_EQ(r.statistics()->message_count, want.message_count);
}

// talker.mcap is the MCAP twin of talker.db3; the bag metadata beside them describes that recording.
TEST(McapRosbag2, ZstdTalkerBagMatchesTheTalkerMetadataYaml) {
  IndexedReader r(bag("talker.mcap").string());
  EXPECT_TRUE(r.used_summary());
  ASSERT_FALSE(r.chunk_indexes().empty());
  for (const auto& ci : r.chunk_indexes()) EXPECT_EQ(ci.compression, "zstd");
  expect_matches(from_mcap(r), from_yaml(YAML::LoadFile(bag("talker_db3_metadata.yaml").string())));
}

TEST(McapRosbag2, TalkerStringsDecodeFromCdr) {
  IndexedReader r(bag("talker.mcap").string());
  ReadMessagesOptions o;
  o.topics = {"/topic"};
  std::vector<std::string> texts;
  r.read_messages(o, [&](const MessageView& v) {
    EXPECT_EQ(v.schema->name, "std_msgs/msg/String");
    EXPECT_EQ(v.schema->encoding, "ros2msg");
    const Bytes& d = v.message.data;
    // CDR: encapsulation header 00 01 00 00 (little-endian), u32 length with the NUL, the chars.
    EXPECT_GE(d.size(), 8u);
    if (d.size() < 8) return false;
    EXPECT_EQ(Bytes(d.begin(), d.begin() + 4), (Bytes{0x00, 0x01, 0x00, 0x00}));
    uint32_t n = 0;
    std::memcpy(&n, d.data() + 4, 4);
    EXPECT_LE(8u + n, d.size());
    EXPECT_EQ(d[8 + n - 1], 0);
    texts.emplace_back(reinterpret_cast<const char*>(d.data() + 8), n - 1);
    return true;
  });
  ASSERT_EQ(texts.size(), 10u);
  for (size_t i = 0; i < texts.size(); ++i) EXPECT_EQ(texts[i], "Hello, world! " + std::to_string(i));
}

// This bag carries its rosbag2 metadata inside, as the MCAP Metadata record "rosbag2".
TEST(McapRosbag2, TopicsAndServicesBagMatchesItsEmbeddedMetadata) {
  IndexedReader r(bag("topics_and_services.mcap").string());
  EXPECT_TRUE(r.used_summary());
  std::string yaml;
  for (const auto& mi : r.metadata_indexes()) {
    if (mi.name == "rosbag2") yaml = r.read_metadata(mi).metadata.at("serialized_metadata");  // the last is final
  }
  ASSERT_FALSE(yaml.empty());
  const BagInfo want = from_yaml(YAML::Load(yaml));
  EXPECT_EQ(want.topics.size(), 5u);
  expect_matches(from_mcap(r), want);
}

}  // namespace
}  // namespace milepost::mcap
