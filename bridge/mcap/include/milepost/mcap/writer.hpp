#pragma once
// Writes an MCAP file: magic and Header, a data section of chunks (or loose records), DataEnd, the
// summary the options ask for, Footer and magic.
//
// A chunk is written and flushed (fflush) the moment it closes, and so are attachments and
// metadata, so a writer killed with SIGKILL leaves every completed chunk on disk for `recover`.
//
// With every option on and the records of a conformance test's .json fed in order, the bytes match
// the official conformance files: the summary holds repeated Schemas, repeated Channels,
// Statistics, MetadataIndexes, AttachmentIndexes and ChunkIndexes in that order, each group then
// listed by a SummaryOffset.
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "milepost/mcap/compression.hpp"
#include "milepost/mcap/crc32.hpp"
#include "milepost/mcap/records.hpp"

namespace milepost::mcap {

struct WriterOptions {
  std::string profile;
  std::string library = "milepost-mcap";
  bool use_chunks = true;
  uint64_t chunk_size = 1024 * 1024;  // uncompressed record bytes that close a chunk
  Compression compression = Compression::Zstd;
  int compression_level = 0;  // zstd level; 0: zstd's default
  bool message_indexes = true;     // "mx": MessageIndex records after each chunk
  bool chunk_indexes = true;       // "chx"
  bool statistics = true;          // "st"
  bool summary_offsets = true;     // "sum"
  bool attachment_indexes = true;  // "ax"
  bool metadata_indexes = true;    // "mdx"
  bool repeat_schemas = true;      // "rsh": Schemas again in the summary
  bool repeat_channels = true;     // "rch": Channels again in the summary
  bool data_section_crc = true;
  bool summary_crc = true;
  bool chunk_crc = true;
  bool attachment_crc = true;
};

class Writer {
 public:
  // Creates (truncates) `path` and writes the magic and Header. Throws std::runtime_error.
  explicit Writer(const std::string& path, WriterOptions options = {});
  ~Writer();  // close()s if still open, swallowing errors
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Registers a schema under the next free id (from 1); returns it.
  uint16_t add_schema(const std::string& name, const std::string& encoding, const Bytes& data);
  // Registers a schema with the id it carries (for copying a file); an id already used throws.
  uint16_t add_schema(const Schema& schema);
  // schema_id 0: no schema. Returns the new channel id (from 1).
  uint16_t add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                       const KeyValueMap& metadata = {});
  uint16_t add_channel(const Channel& channel);

  // The message's channel must have been added; std::invalid_argument otherwise.
  void write(const Message& message);
  void write_attachment(const Attachment& attachment);
  void write_metadata(const Metadata& metadata);

  // Closes the current chunk early (written and flushed) and flushes the file.
  void flush();
  // Writes the last chunk, DataEnd, summary, Footer and magic, and closes the file.
  void close();

  const Statistics& statistics() const { return stats_; }
  uint64_t position() const { return position_; }

 private:
  void write_bytes(const Bytes& bytes);
  void flush_file();
  void write_record(const Record& record);
  void add_to_chunk(const Record& record);
  void close_chunk();
  void write_summary();
  void require_open(const char* what) const;

  WriterOptions options_;
  std::FILE* file_ = nullptr;
  std::string path_;
  uint64_t position_ = 0;
  bool in_data_section_ = true;
  Crc32 data_crc_;
  Crc32 summary_crc_;

  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::vector<uint16_t> schema_order_, channel_order_;

  // The open chunk: its uncompressed records and message indexes.
  Bytes chunk_;
  Timestamp chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::map<uint16_t, MessageIndex> chunk_indexes_by_channel_;

  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<AttachmentIndex> attachment_indexes_;
  std::vector<MetadataIndex> metadata_indexes_;
  Statistics stats_;
};

}  // namespace milepost::mcap
