// Writer -> IndexedReader: many small chunks that overlap in time, each compression; the reader
// must return every message in log-time order and honour topic and time filters.
#include <gtest/gtest.h>

#include <algorithm>

#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/mcap/stream_reader.hpp"
#include "milepost/mcap/writer.hpp"
#include "test_support.hpp"

namespace milepost::mcap {
namespace {

const std::vector<std::string> kTopics = {"/a", "/b", "/c"};

// Log times jump back and forth by more than a chunk spans, so neighbouring chunks overlap.
std::vector<Message> make_messages(size_t n) {
  std::vector<Message> out;
  for (size_t i = 0; i < n; ++i) {
    Message m;
    m.channel_id = static_cast<uint16_t>(1 + i % 3);
    m.sequence = static_cast<uint32_t>(i);
    m.log_time = 1'000'000'000ull + i * 1000 + (i % 11) * 9000;
    m.publish_time = m.log_time - 5;
    m.data.assign(20 + i % 17, static_cast<uint8_t>(i));
    out.push_back(std::move(m));
  }
  return out;
}

void write_file(const std::string& path, const WriterOptions& options, const std::vector<Message>& messages) {
  Writer w(path, options);
  const uint16_t schema = w.add_schema("test/Msg", "ros2msg", {'i', 'n', 't'});
  for (const auto& topic : kTopics) w.add_channel(schema, topic, "cdr", {{"k", topic}});
  for (const auto& m : messages) w.write(m);
  w.write_attachment(Attachment{5, 6, "calib.yaml", "text/yaml", {1, 2, 3}, 0});
  w.write_metadata(Metadata{"info", {{"robot", "truck"}}});
  w.close();
}

// The reference order: log time, ties in the order written.
std::vector<Message> expected(std::vector<Message> all, Timestamp start, Timestamp end,
                              const std::vector<uint16_t>& channels) {
  std::vector<Message> out;
  for (auto& m : all) {
    const bool channel_ok = channels.empty() || std::count(channels.begin(), channels.end(), m.channel_id) > 0;
    if (m.log_time >= start && m.log_time < end && channel_ok) out.push_back(m);
  }
  std::stable_sort(out.begin(), out.end(), [](const Message& a, const Message& b) { return a.log_time < b.log_time; });
  return out;
}

void expect_same(const std::vector<Message>& got, const std::vector<Message>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].sequence, want[i].sequence) << i;
    EXPECT_EQ(got[i].log_time, want[i].log_time) << i;
    EXPECT_EQ(got[i].publish_time, want[i].publish_time) << i;
    EXPECT_EQ(got[i].channel_id, want[i].channel_id) << i;
    EXPECT_EQ(got[i].data, want[i].data) << i;
  }
}

class McapRoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(McapRoundTrip, OverlappingChunksComeBackInLogTimeOrderWithFiltersAndStatistics) {
  test::ScratchDir dir;
  const auto path = (dir / "rt.mcap").string();
  const auto messages = make_messages(600);
  WriterOptions o;
  o.compression = GetParam();
  o.chunk_size = 700;
  write_file(path, o, messages);

  IndexedReader r(path);
  ASSERT_TRUE(r.used_summary());
  ASSERT_TRUE(r.statistics());
  const Statistics& s = *r.statistics();
  EXPECT_EQ(s.message_count, messages.size());
  EXPECT_EQ(s.schema_count, 1);
  EXPECT_EQ(s.channel_count, 3u);
  EXPECT_EQ(s.attachment_count, 1u);
  EXPECT_EQ(s.metadata_count, 1u);
  EXPECT_EQ(s.channel_message_counts, (std::map<uint16_t, uint64_t>{{1, 200}, {2, 200}, {3, 200}}));
  const auto [lo, hi] = std::minmax_element(messages.begin(), messages.end(),
                                            [](const Message& a, const Message& b) { return a.log_time < b.log_time; });
  EXPECT_EQ(s.message_start_time, lo->log_time);
  EXPECT_EQ(s.message_end_time, hi->log_time);
  EXPECT_EQ(s.chunk_count, r.chunk_indexes().size());
  ASSERT_GT(r.chunk_indexes().size(), 20u);
  size_t overlapping = 0;
  for (size_t i = 1; i < r.chunk_indexes().size(); ++i) {
    overlapping += r.chunk_indexes()[i].message_start_time <= r.chunk_indexes()[i - 1].message_end_time ? 1 : 0;
    EXPECT_EQ(r.chunk_indexes()[i].compression, compression_name(GetParam()));
  }
  EXPECT_GT(overlapping, 10u);
  EXPECT_EQ(r.channels().size(), 3u);
  EXPECT_EQ(r.channels().at(2).topic, "/b");
  EXPECT_EQ(r.channels().at(2).metadata.at("k"), "/b");
  EXPECT_EQ(r.schemas().at(1).name, "test/Msg");

  expect_same(r.read_messages(), expected(messages, 0, UINT64_MAX, {}));

  ReadMessagesOptions only_b;
  only_b.topics = {"/b"};
  expect_same(r.read_messages(only_b), expected(messages, 0, UINT64_MAX, {2}));

  ReadMessagesOptions a_and_c;
  a_and_c.topics = {"/a", "/c"};
  expect_same(r.read_messages(a_and_c), expected(messages, 0, UINT64_MAX, {1, 3}));

  const uint64_t before = r.chunks_decompressed();
  ReadMessagesOptions window;
  window.start = 1'000'000'000ull + 200'000;
  window.end = 1'000'000'000ull + 230'000;
  expect_same(r.read_messages(window), expected(messages, window.start, window.end, {}));
  EXPECT_LT(r.chunks_decompressed() - before, r.chunk_indexes().size() / 4) << "read chunks outside the window";

  ReadMessagesOptions none;
  none.topics = {"/nope"};
  EXPECT_TRUE(r.read_messages(none).empty());

  ASSERT_EQ(r.attachment_indexes().size(), 1u);
  EXPECT_EQ(r.read_attachment(r.attachment_indexes()[0]).data, (Bytes{1, 2, 3}));
  ASSERT_EQ(r.metadata_indexes().size(), 1u);
  EXPECT_EQ(r.read_metadata(r.metadata_indexes()[0]).metadata.at("robot"), "truck");

  // The stream reader checks every CRC the writer put in.
  StreamReader stream(path);
  size_t n = 0;
  while (auto e = stream.next()) n += std::holds_alternative<Message>(e->record) ? 1 : 0;
  EXPECT_EQ(n, messages.size());
}

INSTANTIATE_TEST_SUITE_P(EachCompression, McapRoundTrip,
                         ::testing::Values(Compression::None, Compression::Zstd, Compression::Lz4),
                         [](const auto& info) { return info.param == Compression::None ? std::string("none")
                                                                                        : compression_name(info.param); });

TEST(McapIndexedReader, FallsBackToALinearScanWithoutSummaryOrIndexes) {
  test::ScratchDir dir;
  const auto messages = make_messages(120);
  WriterOptions loose;  // messages outside chunks cannot be indexed
  loose.use_chunks = false;
  WriterOptions bare;   // chunks, but no summary at all
  bare.chunk_size = 500;
  bare.chunk_indexes = bare.statistics = bare.repeat_channels = bare.repeat_schemas = false;
  bare.attachment_indexes = bare.metadata_indexes = false;
  for (const auto& [name, o] : {std::pair{"loose", loose}, std::pair{"bare", bare}}) {
    const auto path = (dir / (std::string(name) + ".mcap")).string();
    write_file(path, o, messages);
    IndexedReader r(path);
    EXPECT_FALSE(r.used_summary()) << name;
    EXPECT_EQ(r.channels().size(), 3u) << name;
    ASSERT_TRUE(r.statistics()) << name;
    EXPECT_EQ(r.statistics()->message_count, messages.size()) << name;
    EXPECT_EQ(r.attachment_indexes().size(), 1u) << name;
    ReadMessagesOptions only_c;
    only_c.topics = {"/c"};
    only_c.start = 1'000'000'000ull + 10'000;
    expect_same(r.read_messages(only_c), expected(messages, only_c.start, UINT64_MAX, {3}));
  }
}

TEST(McapWriter, FlushClosesTheChunkEarly) {
  test::ScratchDir dir;
  const auto path = (dir / "f.mcap").string();
  Writer w(path);
  const uint16_t ch = w.add_channel(0, "/x", "raw");
  w.write(Message{ch, 0, 10, 10, {1}});
  w.flush();
  EXPECT_EQ(w.statistics().chunk_count, 1u);
  w.write(Message{ch, 1, 20, 20, {2}});
  w.close();
  IndexedReader r(path);
  EXPECT_EQ(r.chunk_indexes().size(), 2u);
  EXPECT_EQ(r.read_messages().size(), 2u);
}

TEST(McapWriter, RejectsMessagesOnUnknownChannels) {
  test::ScratchDir dir;
  Writer w((dir / "x.mcap").string());
  EXPECT_THROW(w.write(Message{7, 0, 0, 0, {}}), std::invalid_argument);
  EXPECT_THROW(w.add_channel(3, "/t", "cdr"), std::invalid_argument);
}

}  // namespace
}  // namespace milepost::mcap
