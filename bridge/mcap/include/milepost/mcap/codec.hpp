#pragma once
// Serialization of records to and from bytes (specification section "Serialization"): integers
// little-endian, strings and byte arrays with a u32 length, arrays and maps with a u32 length in
// bytes, chunk records and attachment data with a u64 length, a message's data the rest of its
// record. Parsing ignores bytes after the known fields, as the specification asks of readers.
#include <cstddef>
#include <cstdint>
#include <string>

#include "milepost/mcap/records.hpp"

namespace milepost::mcap {

// Where a record sits, for error messages: its file offset, or its offset in the uncompressed
// records of the chunk at `chunk_offset`.
struct RecordLocation {
  uint64_t offset = 0;
  bool in_chunk = false;
  uint64_t chunk_offset = 0;

  uint64_t file_offset() const { return in_chunk ? chunk_offset : offset; }
  // "offset 1234" or "offset 57 in the chunk at offset 1234"
  std::string describe() const;
};

// Opcode, content length and content of `record`, appended to `out`.
void append_record(Bytes& out, const Record& record);
// The content alone (what follows the 9-byte prefix).
Bytes encode_content(const Record& record);

// Parses one record's content. Throws FormatError naming `where` when a field runs past `size`.
Record parse_record(uint8_t opcode, const uint8_t* content, size_t size, const RecordLocation& where);

// The number of content bytes an Attachment's crc covers (every field before it).
size_t attachment_crc_span(const Attachment& attachment);

// Little-endian helpers shared by the reader and writer.
void put_u16(Bytes& out, uint16_t v);
void put_u32(Bytes& out, uint32_t v);
void put_u64(Bytes& out, uint64_t v);
uint64_t get_u64(const uint8_t* p);
uint32_t get_u32(const uint8_t* p);

}  // namespace milepost::mcap
