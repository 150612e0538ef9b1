// recover(): a file cut inside chunk k gives back exactly the messages of chunks 0..k-1, in a new
// file the indexed reader accepts; a writer killed with SIGKILL loses only its open chunk.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>

#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/mcap/recover.hpp"
#include "milepost/mcap/stream_reader.hpp"
#include "milepost/mcap/writer.hpp"
#include "test_support.hpp"

namespace milepost::mcap {
namespace {

void write_recording(Writer& w, uint32_t count, const std::function<void(uint32_t)>& after_each = {}) {
  const uint16_t s = w.add_schema("std_msgs/msg/String", "ros2msg", {'s'});
  const uint16_t a = w.add_channel(s, "/chatter", "cdr");
  const uint16_t b = w.add_channel(0, "/raw", "raw");
  w.write_metadata(Metadata{"robot", {{"name", "truck-1"}}});
  for (uint32_t i = 0; i < count; ++i) {
    w.write(Message{i % 3 ? a : b, i, 1000 + i * 10, 1000 + i * 10, Bytes(40, static_cast<uint8_t>(i))});
    if (after_each) after_each(i);
  }
}

std::vector<uint32_t> sequences(const std::vector<Message>& messages) {
  std::vector<uint32_t> out;
  for (const auto& m : messages) out.push_back(m.sequence);
  std::sort(out.begin(), out.end());
  return out;
}

TEST(McapRecover, FileCutInsideChunkKKeepsExactlyChunksBeforeIt) {
  test::ScratchDir dir;
  const auto full = (dir / "full.mcap").string();
  WriterOptions o;
  o.chunk_size = 600;
  {
    Writer w(full, o);
    write_recording(w, 200);
    w.write_attachment(Attachment{3, 4, "late.bin", "application/octet-stream", {1}, 0});
    w.close();
  }
  const Bytes bytes = test::read_file(full);
  IndexedReader index(full);
  const auto& chunks = index.chunk_indexes();
  ASSERT_GE(chunks.size(), 8u);

  for (size_t k : {size_t{1}, size_t{4}, chunks.size() - 1}) {
    SCOPED_TRACE("cut inside chunk " + std::to_string(k));
    // The messages of chunks 0..k-1, decoded chunk by chunk from the intact file.
    std::vector<Message> want;
    for (size_t i = 0; i < k; ++i) {
      const Bytes rec(bytes.begin() + static_cast<long>(chunks[i].chunk_start_offset),
                      bytes.begin() + static_cast<long>(chunks[i].chunk_start_offset + chunks[i].chunk_length));
      const Record chunk = parse_record(rec[0], rec.data() + 9, rec.size() - 9, {});
      for (const auto& r : read_chunk_records(std::get<Chunk>(chunk), chunks[i].chunk_start_offset)) {
        if (const auto* m = std::get_if<Message>(&r.record)) want.push_back(*m);
      }
    }
    const uint64_t cut = chunks[k].chunk_start_offset + chunks[k].chunk_length / 2;
    const auto truncated = dir / "cut.mcap";
    test::write_file(truncated, Bytes(bytes.begin(), bytes.begin() + static_cast<long>(cut)));
    const auto out = (dir / "recovered.mcap").string();
    const RecoverResult r = recover(truncated.string(), out);
    EXPECT_FALSE(r.complete);
    EXPECT_EQ(r.chunks, k);
    EXPECT_EQ(r.messages, want.size());
    EXPECT_EQ(r.schemas, 1u);
    EXPECT_EQ(r.channels, 2u);
    EXPECT_EQ(r.metadata, 1u);
    EXPECT_EQ(r.valid_end, chunks[k].chunk_start_offset) << r.stop_reason;
    EXPECT_EQ(r.bytes_lost, cut - chunks[k].chunk_start_offset);
    EXPECT_NE(r.stop_reason.find("offset " + std::to_string(chunks[k].chunk_start_offset)), std::string::npos)
        << r.stop_reason;

    IndexedReader back(out);
    EXPECT_TRUE(back.used_summary());
    ASSERT_TRUE(back.statistics());
    EXPECT_EQ(back.statistics()->message_count, want.size());
    EXPECT_EQ(back.channels().at(1).topic, "/chatter");
    EXPECT_EQ(back.schemas().at(1).name, "std_msgs/msg/String");
    ASSERT_EQ(back.metadata_indexes().size(), 1u);
    const auto got = back.read_messages();
    EXPECT_EQ(sequences(got), sequences(want));
    EXPECT_TRUE(std::is_sorted(got.begin(), got.end(),
                               [](const Message& a, const Message& b) { return a.log_time < b.log_time; }));
    for (const auto& m : got) EXPECT_EQ(m.data, Bytes(40, static_cast<uint8_t>(m.sequence)));
  }
}

TEST(McapRecover, CompleteFileIsCopiedWhole) {
  test::ScratchDir dir;
  const auto in = (dir / "in.mcap").string();
  {
    Writer w(in);
    write_recording(w, 50);
    w.write_attachment(Attachment{3, 4, "a", "b", {1, 2}, 0});
    w.close();
  }
  const RecoverResult r = recover(in, (dir / "out.mcap").string());
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.bytes_lost, 0u);
  EXPECT_EQ(r.messages, 50u);
  EXPECT_EQ(r.attachments, 1u);
  EXPECT_EQ(IndexedReader((dir / "out.mcap").string()).read_messages().size(), 50u);
}

TEST(McapRecover, WriterKilledWithSigkillLosesOnlyItsOpenChunk) {
  test::ScratchDir dir;
  const auto path = (dir / "killed.mcap").string();
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The child must never return into the test runner: every path ends in SIGKILL or _exit.
    try {
      close(fds[0]);
      WriterOptions o;
      o.chunk_size = 500;
      Writer w(path, o);
      uint32_t in_closed_chunks = 0;
      write_recording(w, 1000, [&](uint32_t i) {
        if (w.statistics().chunk_count == 5 && in_closed_chunks == 0) in_closed_chunks = i + 1;
        if (in_closed_chunks != 0 && i == in_closed_chunks + 3) {
          // Three messages sit in the open chunk, in memory only.
          if (write(fds[1], &in_closed_chunks, sizeof in_closed_chunks) != sizeof in_closed_chunks) _exit(3);
          kill(getpid(), SIGKILL);
        }
      });
    } catch (...) {
      _exit(5);
    }
    _exit(4);
  }
  close(fds[1]);
  uint32_t expected_messages = 0;
  const ssize_t got = read(fds[0], &expected_messages, sizeof expected_messages);
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "child status " << status;
  ASSERT_EQ(got, static_cast<ssize_t>(sizeof expected_messages));

  const auto out = (dir / "recovered.mcap").string();
  const RecoverResult r = recover(path, out);
  EXPECT_EQ(r.chunks, 5u);
  EXPECT_EQ(r.messages, expected_messages);
  EXPECT_EQ(r.metadata, 1u);
  const auto messages = IndexedReader(out).read_messages();
  ASSERT_EQ(messages.size(), expected_messages);
  for (uint32_t i = 0; i < expected_messages; ++i) EXPECT_EQ(messages[i].sequence, i);
}

TEST(McapRecover, CorruptChunkInTheMiddleIsSkippedAndTheRestKept) {
  test::ScratchDir dir;
  const auto in = (dir / "in.mcap").string();
  WriterOptions o;
  o.chunk_size = 600;
  o.compression = Compression::None;
  {
    Writer w(in, o);
    write_recording(w, 100);
    w.close();
  }
  Bytes bytes = test::read_file(in);
  const auto chunks = IndexedReader(in).chunk_indexes();
  ASSERT_GE(chunks.size(), 4u);
  bytes[chunks[2].chunk_start_offset + chunks[2].chunk_length - 3] ^= 0xFF;
  test::write_file(dir / "bad.mcap", bytes);
  const RecoverResult r = recover((dir / "bad.mcap").string(), (dir / "out.mcap").string());
  EXPECT_EQ(r.corrupt_chunks, 1u);
  EXPECT_EQ(r.chunks, chunks.size() - 1);
  EXPECT_TRUE(r.complete);
  EXPECT_LT(IndexedReader((dir / "out.mcap").string()).read_messages().size(), 100u);
}

}  // namespace
}  // namespace milepost::mcap
