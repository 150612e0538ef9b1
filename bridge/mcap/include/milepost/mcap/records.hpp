#pragma once
// The MCAP records (format version 0x30 "0"), one struct per opcode, with the field names of the
// specification. A record read from a file is a `Record`; opcodes this library does not know are
// kept as `UnknownRecord` so a reader can skip them.
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace milepost::mcap {

using Timestamp = uint64_t;  // nanoseconds since an epoch the recording chose
using Bytes = std::vector<uint8_t>;
using KeyValueMap = std::map<std::string, std::string>;

// 0x89 "MCAP" '0' "\r\n": starts and ends every file.
inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
inline constexpr size_t kMagicSize = sizeof(kMagic);
// opcode (u8) + content length (u64)
inline constexpr size_t kRecordPrefixSize = 9;
// A Footer record is always 20 bytes of content.
inline constexpr size_t kFooterRecordSize = kRecordPrefixSize + 20;

enum class Opcode : uint8_t {
  Header = 0x01,
  Footer = 0x02,
  Schema = 0x03,
  Channel = 0x04,
  Message = 0x05,
  Chunk = 0x06,
  MessageIndex = 0x07,
  ChunkIndex = 0x08,
  Attachment = 0x09,
  AttachmentIndex = 0x0A,
  Statistics = 0x0B,
  Metadata = 0x0C,
  MetadataIndex = 0x0D,
  SummaryOffset = 0x0E,
  DataEnd = 0x0F,
};

// "Schema" for Opcode::Schema, "opcode 0x9a" for an unknown one.
std::string opcode_name(uint8_t opcode);

struct Header {
  std::string profile;
  std::string library;
};

struct Footer {
  uint64_t summary_start = 0;
  uint64_t summary_offset_start = 0;
  uint32_t summary_crc = 0;
};

struct Schema {
  uint16_t id = 0;
  std::string name;
  std::string encoding;
  Bytes data;
};

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;  // 0: no schema
  std::string topic;
  std::string message_encoding;
  KeyValueMap metadata;
};

struct Message {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  Timestamp log_time = 0;
  Timestamp publish_time = 0;
  Bytes data;
};

struct Chunk {
  Timestamp message_start_time = 0;
  Timestamp message_end_time = 0;
  uint64_t uncompressed_size = 0;
  uint32_t uncompressed_crc = 0;  // 0: not computed
  std::string compression;        // "", "zstd" or "lz4"
  Bytes records;                  // compressed with `compression`
};

struct MessageIndex {
  uint16_t channel_id = 0;
  // (log_time, offset of the Message record in the uncompressed chunk records)
  std::vector<std::pair<Timestamp, uint64_t>> records;
};

struct ChunkIndex {
  Timestamp message_start_time = 0;
  Timestamp message_end_time = 0;
  uint64_t chunk_start_offset = 0;
  uint64_t chunk_length = 0;  // whole record, opcode and length included
  std::map<uint16_t, uint64_t> message_index_offsets;
  uint64_t message_index_length = 0;
  std::string compression;
  uint64_t compressed_size = 0;
  uint64_t uncompressed_size = 0;
};

struct Attachment {
  Timestamp log_time = 0;
  Timestamp create_time = 0;
  std::string name;
  std::string media_type;
  Bytes data;
  uint32_t crc = 0;  // of the preceding fields; 0: not computed
};

struct AttachmentIndex {
  uint64_t offset = 0;
  uint64_t length = 0;
  Timestamp log_time = 0;
  Timestamp create_time = 0;
  uint64_t data_size = 0;
  std::string name;
  std::string media_type;
};

struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0;
  uint32_t attachment_count = 0;
  uint32_t metadata_count = 0;
  uint32_t chunk_count = 0;
  Timestamp message_start_time = 0;
  Timestamp message_end_time = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
};

struct Metadata {
  std::string name;
  KeyValueMap metadata;
};

struct MetadataIndex {
  uint64_t offset = 0;
  uint64_t length = 0;
  std::string name;
};

struct SummaryOffset {
  uint8_t group_opcode = 0;
  uint64_t group_start = 0;
  uint64_t group_length = 0;
};

struct DataEnd {
  uint32_t data_section_crc = 0;  // 0: not computed
};

// A record whose opcode this library does not know (0x10..0xFF, 0x00); its content is kept.
struct UnknownRecord {
  uint8_t opcode = 0;
  Bytes content;
};

using Record = std::variant<Header, Footer, Schema, Channel, Message, Chunk, MessageIndex, ChunkIndex,
                            Attachment, AttachmentIndex, Statistics, Metadata, MetadataIndex,
                            SummaryOffset, DataEnd, UnknownRecord>;

uint8_t opcode_of(const Record& record);

// A malformed, truncated or corrupt file. `offset` is the byte offset in the file where the problem
// was found; what() names it.
class FormatError : public std::runtime_error {
 public:
  FormatError(uint64_t offset, const std::string& message);
  uint64_t offset() const { return offset_; }

 private:
  uint64_t offset_;
};

}  // namespace milepost::mcap
