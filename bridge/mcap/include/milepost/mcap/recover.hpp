#pragma once
// Salvages a damaged MCAP file, typically one whose writer died: no summary, no Footer, a chunk
// cut off half way. Everything up to the last complete record is kept (schemas, channels,
// attachments, metadata, the messages of every intact chunk and loose messages) and written to a
// new, valid, indexed file.
#include <cstdint>
#include <string>

#include "milepost/mcap/writer.hpp"

namespace milepost::mcap {

struct RecoverResult {
  uint64_t schemas = 0;
  uint64_t channels = 0;
  uint64_t messages = 0;
  uint64_t attachments = 0;
  uint64_t metadata = 0;
  uint64_t chunks = 0;          // intact chunks whose messages were kept
  uint64_t corrupt_chunks = 0;  // complete chunk records whose contents failed to decode
  uint64_t corrupt_attachments = 0;  // attachments whose CRC did not match
  uint64_t valid_end = 0;       // offset just past the last complete record
  uint64_t bytes_lost = 0;      // bytes from valid_end to the end of the input
  bool complete = false;        // the data section read cleanly to its DataEnd record
  std::string stop_reason;      // the FormatError that ended the scan, if any
};

// `options` shape the output (compression, chunk size...); the input's profile is kept, and its
// schema and channel ids. Throws std::runtime_error if the input has no valid magic and Header,
// or the output cannot be written.
RecoverResult recover(const std::string& in_path, const std::string& out_path, WriterOptions options = {});

}  // namespace milepost::mcap
