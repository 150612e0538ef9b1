#pragma once
// Reads an MCAP file through its summary: header, schemas, channels, statistics and the indexes
// come from the Footer and summary section without touching the data section; messages are read
// in log-time order from just the chunks that can hold what was asked for.
//
// A file without a summary or chunk indexes is read by one linear scan instead (the summary's
// contents are then rebuilt from the data section).
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "milepost/mcap/byte_source.hpp"
#include "milepost/mcap/records.hpp"

namespace milepost::mcap {

struct ReadMessagesOptions {
  Timestamp start = 0;                                    // log_time >= start
  Timestamp end = std::numeric_limits<Timestamp>::max();  // log_time < end
  std::vector<std::string> topics;                        // empty: every topic
};

struct MessageView {
  const Message& message;
  const Channel& channel;
  const Schema* schema;  // nullptr for a schemaless channel
};

class IndexedReader {
 public:
  // Throws FormatError for a malformed file, std::runtime_error when it cannot be read.
  explicit IndexedReader(const std::string& path);
  explicit IndexedReader(std::shared_ptr<const ByteSource> source);

  const Header& header() const { return header_; }
  const Footer& footer() const { return footer_; }
  // True when schemas, channels and indexes came from the summary; false after a linear scan.
  bool used_summary() const { return used_summary_; }

  const std::map<uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<uint16_t, Channel>& channels() const { return channels_; }
  // From the summary, or computed by the linear scan.
  const std::optional<Statistics>& statistics() const { return statistics_; }
  const std::vector<ChunkIndex>& chunk_indexes() const { return chunk_indexes_; }
  const std::vector<AttachmentIndex>& attachment_indexes() const { return attachment_indexes_; }
  const std::vector<MetadataIndex>& metadata_indexes() const { return metadata_indexes_; }

  // Calls `on_message` for each selected message in log-time order (ties in file order). Chunks
  // that overlap in time are merged. Return false from the callback to stop early.
  void read_messages(const ReadMessagesOptions& options, const std::function<bool(const MessageView&)>& on_message);
  std::vector<Message> read_messages(const ReadMessagesOptions& options = {});

  Attachment read_attachment(const AttachmentIndex& index) const;
  Metadata read_metadata(const MetadataIndex& index) const;

  // How many chunks read_messages has decompressed since the reader opened.
  uint64_t chunks_decompressed() const { return chunks_decompressed_; }

 private:
  bool read_summary();
  void scan();
  std::vector<std::pair<uint64_t, Message>> load_chunk(const ChunkIndex& index);
  void learn(const Record& record);
  std::vector<uint16_t> wanted_channels(const ReadMessagesOptions& options) const;

  std::shared_ptr<const ByteSource> source_;
  Header header_;
  Footer footer_;
  bool used_summary_ = false;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::optional<Statistics> statistics_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<AttachmentIndex> attachment_indexes_;
  std::vector<MetadataIndex> metadata_indexes_;
  // Filled by the linear scan: messages outside chunks, with their file offsets.
  std::vector<std::pair<uint64_t, Message>> loose_messages_;
  uint64_t chunks_decompressed_ = 0;
};

}  // namespace milepost::mcap
