#pragma once
// Reads every record of an MCAP file in file order, from the leading to the trailing magic.
//
// Truncation and corruption surface as FormatError naming the byte offset ("truncated Chunk record
// at offset 1234: needs 5000 bytes, 12 left"); the reader never reads past the data it has. CRCs
// that the file carries (non-zero) are checked: data section (DataEnd), summary (Footer), chunk
// records (Chunk uncompressed_crc) and attachments.
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "milepost/mcap/byte_source.hpp"
#include "milepost/mcap/codec.hpp"
#include "milepost/mcap/crc32.hpp"
#include "milepost/mcap/records.hpp"

namespace milepost::mcap {

struct StreamReaderOptions {
  // Report the Schema/Channel/Message records inside each chunk in its place, instead of the Chunk.
  bool expand_chunks = true;
  bool validate_crcs = true;
  // Report records with opcodes this library does not know (otherwise they are skipped).
  bool report_unknown = false;
};

struct RecordEntry {
  Record record;
  RecordLocation location;
  uint64_t length = 0;  // whole record: opcode, length prefix and content
};

class StreamReader {
 public:
  explicit StreamReader(const std::string& path, StreamReaderOptions options = {});
  explicit StreamReader(std::shared_ptr<const ByteSource> source, StreamReaderOptions options = {});

  // The next record, or nullopt once the Footer and the trailing magic have been read.
  std::optional<RecordEntry> next();

  // File offset just past the last complete top-level record read so far.
  uint64_t position() const { return position_; }
  uint64_t file_size() const { return source_->size(); }
  const ByteSource& source() const { return *source_; }

 private:
  void read_magic(uint64_t offset, const char* which);
  RecordEntry read_top_level();

  std::shared_ptr<const ByteSource> source_;
  StreamReaderOptions options_;
  uint64_t position_ = 0;
  bool started_ = false;
  bool seen_header_ = false;
  bool seen_footer_ = false;
  bool finished_ = false;
  bool in_data_section_ = true;
  Crc32 data_crc_;
  std::deque<RecordEntry> chunk_records_;
};

// Decompresses a chunk (at file offset `chunk_offset`), checks its CRC when `validate_crc` and it
// carries one, and parses the records inside. Throws FormatError.
std::vector<RecordEntry> read_chunk_records(const Chunk& chunk, uint64_t chunk_offset, bool validate_crc = true);

// The records of an uncompressed chunk body; `chunk_offset` names the chunk in errors.
std::vector<RecordEntry> parse_records(const uint8_t* data, size_t size, uint64_t chunk_offset);

}  // namespace milepost::mcap
