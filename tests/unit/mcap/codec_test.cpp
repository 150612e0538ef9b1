// Record serialization, CRC-32 and compression on their own.
#include <gtest/gtest.h>

#include <cstring>

#include "milepost/mcap/codec.hpp"
#include "milepost/mcap/compression.hpp"
#include "milepost/mcap/crc32.hpp"
#include "milepost/mcap/stream_reader.hpp"
#include "test_support.hpp"

namespace milepost::mcap {
namespace {

TEST(McapCrc32, MatchesZlibCheckValues) {
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(crc32("", 0), 0u);
  // Incremental updates across odd boundaries give the one-shot value.
  const std::string text = "The quick brown fox jumps over the lazy dog";
  EXPECT_EQ(crc32(text.data(), text.size()), 0x414FA339u);
  Crc32 c;
  c.update(text.data(), 5);
  c.update(text.data() + 5, 11);
  c.update(text.data() + 16, text.size() - 16);
  EXPECT_EQ(c.value(), 0x414FA339u);
}

// A brute-force bitwise CRC, the reference for the table-driven one.
uint32_t crc32_bitwise(const uint8_t* p, size_t n) {
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
  }
  return ~c;
}

TEST(McapCrc32, TableDrivenAgreesWithBitwiseReference) {
  Bytes data(1000);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<uint8_t>(i * 131 + 7);
  for (size_t n : {0u, 1u, 3u, 4u, 7u, 64u, 999u, 1000u}) {
    EXPECT_EQ(crc32(data.data(), n), crc32_bitwise(data.data(), n)) << n;
  }
}

std::vector<Record> one_of_each() {
  return {Header{"ros2", "lib"},
          Footer{10, 20, 30},
          Schema{1, "pkg/Msg", "ros2msg", {1, 2, 3}},
          Channel{2, 1, "/t", "cdr", {{"a", "b"}, {"c", ""}}},
          Message{2, 7, 100, 99, {9, 8, 7, 6}},
          Chunk{1, 2, 3, 4, "zstd", {5, 6}},
          MessageIndex{2, {{100, 0}, {50, 38}}},
          ChunkIndex{1, 2, 3, 4, {{2, 77}, {3, 88}}, 5, "lz4", 6, 7},
          Attachment{1, 2, "a.txt", "text/plain", {1}, 0xABCD},
          AttachmentIndex{1, 2, 3, 4, 5, "a.txt", "text/plain"},
          Statistics{1, 2, 3, 4, 5, 6, 7, 8, {{1, 9}}},
          Metadata{"m", {{"k", "v"}}},
          MetadataIndex{1, 2, "m"},
          SummaryOffset{3, 4, 5},
          DataEnd{0xDEADBEEF}};
}

TEST(McapCodec, EveryRecordTypeRoundTrips) {
  for (const Record& r : one_of_each()) {
    Bytes bytes;
    append_record(bytes, r);
    ASSERT_GE(bytes.size(), kRecordPrefixSize);
    EXPECT_EQ(bytes[0], opcode_of(r));
    EXPECT_EQ(get_u64(bytes.data() + 1), bytes.size() - kRecordPrefixSize);
    const Record back = parse_record(bytes[0], bytes.data() + 9, bytes.size() - 9, {});
    EXPECT_EQ(test::to_conformance(back).dump(), test::to_conformance(r).dump());
  }
}

TEST(McapCodec, ExtraBytesAfterKnownFieldsAreIgnored) {
  for (const Record& r : one_of_each()) {
    if (std::holds_alternative<Message>(r)) continue;  // a message's data is the rest of its record
    Bytes content = encode_content(r);
    content.insert(content.end(), {0x01, 0xFF, 0xFF});
    const Record back = parse_record(opcode_of(r), content.data(), content.size(), {});
    EXPECT_EQ(test::to_conformance(back).dump(), test::to_conformance(r).dump());
  }
}

TEST(McapCodec, ShortRecordNamesTheFieldAndOffset) {
  Bytes content = encode_content(Schema{1, "name", "enc", {1, 2, 3, 4}});
  content.resize(content.size() - 2);
  try {
    parse_record(0x03, content.data(), content.size(), {1234, false, 0});
    FAIL() << "no error";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.offset(), 1234u);
    EXPECT_NE(std::string(e.what()).find("at offset 1234"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'data'"), std::string::npos) << e.what();
  }
}

TEST(McapCodec, UnknownOpcodesAreSkippedByTheStreamReader) {
  Bytes file(kMagic, kMagic + kMagicSize);
  append_record(file, Header{"", ""});
  append_record(file, UnknownRecord{0x80, {1, 2, 3}});
  append_record(file, DataEnd{0});
  append_record(file, Footer{});
  file.insert(file.end(), kMagic, kMagic + kMagicSize);
  StreamReader reader(std::make_shared<BufferSource>(file));
  std::vector<std::string> types;
  while (auto e = reader.next()) types.push_back(opcode_name(opcode_of(e->record)));
  EXPECT_EQ(types, (std::vector<std::string>{"Header", "DataEnd", "Footer"}));

  StreamReaderOptions all;
  all.report_unknown = true;
  StreamReader reporting(std::make_shared<BufferSource>(file), all);
  size_t n = 0;
  while (auto e = reporting.next()) n += std::holds_alternative<UnknownRecord>(e->record) ? 1 : 0;
  EXPECT_EQ(n, 1u);
}

TEST(McapCompression, ZstdAndLz4FramesRoundTrip) {
  Bytes data(100000);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<uint8_t>((i / 7) % 251);
  for (Compression c : {Compression::None, Compression::Zstd, Compression::Lz4}) {
    const Bytes packed = compress(c, data.data(), data.size());
    if (c != Compression::None) {
      EXPECT_LT(packed.size(), data.size() / 4);
    }
    EXPECT_EQ(decompress(compression_name(c), packed, data.size(), 0), data);
  }
  // The LZ4 frame magic, not the raw block format.
  const Bytes lz4 = compress(Compression::Lz4, data.data(), data.size());
  EXPECT_EQ(get_u32(lz4.data()), 0x184D2204u);
}

TEST(McapCompression, WrongSizeOrCorruptStreamIsAFormatError) {
  Bytes data(5000, 42);
  for (Compression c : {Compression::Zstd, Compression::Lz4}) {
    const Bytes packed = compress(c, data.data(), data.size());
    EXPECT_THROW(decompress(compression_name(c), packed, data.size() - 1, 77), FormatError);
    EXPECT_THROW(decompress(compression_name(c), packed, data.size() + 1, 77), FormatError);
    EXPECT_THROW(decompress(compression_name(c), packed, uint64_t{1} << 60, 77), FormatError);
    Bytes cut(packed.begin(), packed.begin() + static_cast<long>(packed.size() / 2));
    EXPECT_THROW(decompress(compression_name(c), cut, data.size(), 77), FormatError);
  }
  EXPECT_THROW(decompress("brotli", data, data.size(), 77), FormatError);
}

}  // namespace
}  // namespace milepost::mcap
