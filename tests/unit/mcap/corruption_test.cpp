// Truncated and corrupted files: every failure is a FormatError naming a byte offset, never a
// crash or another exception.
#include <gtest/gtest.h>

#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/mcap/stream_reader.hpp"
#include "milepost/mcap/writer.hpp"
#include "test_support.hpp"

namespace milepost::mcap {
namespace {

Bytes small_file(Compression compression) {
  test::ScratchDir dir;
  const auto path = (dir / "small.mcap").string();
  WriterOptions o;
  o.compression = compression;
  o.chunk_size = 300;
  {
    Writer w(path, o);
    const uint16_t s = w.add_schema("s", "jsonschema", {'{', '}'});
    const uint16_t a = w.add_channel(s, "/a", "json");
    const uint16_t b = w.add_channel(0, "/b", "raw");
    for (uint32_t i = 0; i < 30; ++i) w.write(Message{i % 2 ? a : b, i, 100 + i, 100 + i, Bytes(12, static_cast<uint8_t>(i))});
    w.write_attachment(Attachment{1, 2, "n", "t", {4, 5}, 0});
    w.write_metadata(Metadata{"m", {{"k", "v"}}});
    w.close();
  }
  return test::read_file(path);
}

// Reads everything; returns "" when the file read cleanly, else the FormatError's message.
std::string stream_all(const Bytes& bytes, uint64_t* error_offset = nullptr) {
  try {
    StreamReader r(std::make_shared<BufferSource>(bytes));
    while (r.next()) {
    }
    return "";
  } catch (const FormatError& e) {
    if (error_offset) *error_offset = e.offset();
    return e.what();
  }
}

TEST(McapCorruption, EveryPrefixOfAFileIsAFormatErrorNamingAnOffset) {
  for (Compression c : {Compression::None, Compression::Zstd}) {
    const Bytes file = small_file(c);
    ASSERT_EQ(stream_all(file), "");
    for (size_t n = 0; n < file.size(); ++n) {
      const Bytes prefix(file.begin(), file.begin() + static_cast<long>(n));
      uint64_t offset = UINT64_MAX;
      const std::string what = stream_all(prefix, &offset);
      ASSERT_FALSE(what.empty()) << "prefix of " << n << " bytes read as complete";
      EXPECT_NE(what.find("offset "), std::string::npos) << what;
      EXPECT_LE(offset, n) << what;
      // The indexed reader finds no footer and scans: the same kind of error.
      try {
        IndexedReader r(std::make_shared<BufferSource>(prefix));
        ADD_FAILURE() << "IndexedReader opened a prefix of " << n << " bytes";
      } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("offset "), std::string::npos) << e.what();
      }
    }
  }
}

TEST(McapCorruption, TruncationMessageSaysWhatWasNeeded) {
  const Bytes file = small_file(Compression::None);
  const Bytes cut(file.begin(), file.begin() + 60);
  const std::string what = stream_all(cut);
  EXPECT_NE(what.find("truncated"), std::string::npos) << what;
  EXPECT_NE(what.find("needs"), std::string::npos) << what;
  EXPECT_NE(what.find("left"), std::string::npos) << what;
}

TEST(McapCorruption, EveryFlippedByteIsDetected) {
  const Bytes file = small_file(Compression::None);
  for (size_t i = 0; i < file.size(); ++i) {
    Bytes bad = file;
    bad[i] ^= 0x5A;
    const std::string what = stream_all(bad);
    EXPECT_FALSE(what.empty()) << "a flipped byte at offset " << i << " went unnoticed";
    EXPECT_NE(what.find("offset "), std::string::npos) << what;
  }
}

TEST(McapCorruption, FlippedByteInsideAChunkIsACrcErrorAtTheChunk) {
  for (Compression c : {Compression::None, Compression::Zstd, Compression::Lz4}) {
    const Bytes file = small_file(c);
    IndexedReader index(std::make_shared<BufferSource>(file));
    ASSERT_GT(index.chunk_indexes().size(), 2u);
    const ChunkIndex& ci = index.chunk_indexes()[1];
    // The last byte of the chunk's records: message payload, past the compression headers.
    Bytes bad = file;
    bad[ci.chunk_start_offset + ci.chunk_length - 1] ^= 0x01;
    uint64_t offset = 0;
    const std::string what = stream_all(bad, &offset);
    EXPECT_EQ(offset, ci.chunk_start_offset) << what;
    EXPECT_NE(what.find("offset " + std::to_string(ci.chunk_start_offset)), std::string::npos) << what;
    if (c == Compression::None) {
      EXPECT_NE(what.find("CRC mismatch"), std::string::npos) << what;
    }
    // Reading messages through the index hits the same chunk.
    IndexedReader bad_index(std::make_shared<BufferSource>(bad));
    EXPECT_THROW(bad_index.read_messages(), FormatError);
  }
}

TEST(McapCorruption, NotAnMcapFileIsRejectedAtOffsetZero) {
  const std::string text = "hello, this is not an mcap file at all";
  const Bytes bytes(text.begin(), text.end());
  uint64_t offset = 99;
  const std::string what = stream_all(bytes, &offset);
  EXPECT_EQ(offset, 0u);
  EXPECT_NE(what.find("magic"), std::string::npos) << what;
  EXPECT_THROW(IndexedReader(std::make_shared<BufferSource>(bytes)), FormatError);
}

}  // namespace
}  // namespace milepost::mcap
