#pragma once
// Recording DDS samples into MCAP without per-type code: what arrives is the serialized payload
// and the writer's type name (learned from discovery). Our own types get an `omgidl` schema (the
// self-contained IDL text, so Foxglove decodes them with no plugin); types we do not know are
// recorded schemaless with their DDS type name in the channel metadata, so a replay can publish
// them again under the same type.
//
// Writing happens on a background thread behind a bounded queue, so a DDS callback never waits
// for compression or the disk. Every closed chunk is flushed at once, and a chunk is closed at
// least every `flush_period_ns`, so a recorder killed with SIGKILL leaves all but the last
// moments on disk for `milepost-mcap recover`.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "milepost/common/qos.hpp"
#include "milepost/mcap/compression.hpp"
#include "milepost/mcap/writer.hpp"

namespace milepost::record {

struct RecordingOptions {
  // "run.mcap"; with splitting: "run_0000.mcap", "run_0001.mcap", ...
  std::string output = "recording.mcap";
  mcap::Compression compression = mcap::Compression::Zstd;
  uint64_t chunk_size = 4 * 1024 * 1024;
  // 0 = never split
  uint64_t split_size_bytes = 0;
  uint64_t split_duration_ns = 0;
  // A chunk is closed (and flushed) at least this often.
  uint64_t flush_period_ns = 1000000000ULL;
  // Bytes waiting for the writer thread before samples are dropped (and counted).
  uint64_t queue_limit_bytes = 1024ULL * 1024 * 1024;
};

struct IncomingSample {
  std::string topic;
  std::string type;
  QosSpec qos;
  uint64_t log_time = 0;      // receive time, ns since the epoch
  uint64_t publish_time = 0;  // source timestamp, ns since the epoch
  std::vector<uint8_t> data;  // serialized payload, encapsulation header included
};

struct TopicStats {
  std::string type;
  uint64_t messages = 0;
  uint64_t bytes = 0;
};

// The schema record for a DDS type: omgidl for types of our IDL, none (id 0) otherwise.
struct SchemaChoice {
  bool known = false;
  std::string name;
  std::string encoding;
  std::string text;
};
SchemaChoice schema_for_type(const std::string& dds_type);

// Channel metadata that lets a replayer restore the writer: its DDS type and QoS.
mcap::KeyValueMap channel_metadata(const std::string& dds_type, const QosSpec& qos);
// Reads channel_metadata back; false when the keys are missing or malformed.
bool parse_channel_metadata(const mcap::KeyValueMap& metadata, std::string& dds_type, QosSpec& qos);

class RecordingWriter {
 public:
  explicit RecordingWriter(RecordingOptions options);
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // Thread-safe; never blocks on the disk. False when the queue is full (the sample is dropped).
  bool push(IncomingSample sample);
  // Writes what is queued, closes the file (summary, footer) and stops the thread. Idempotent.
  void close();

  std::vector<std::string> files() const;
  std::map<std::string, TopicStats> stats() const;
  uint64_t dropped() const;
  uint64_t bytes_written() const;
  // The exception text if the writer thread failed (disk full, ...); empty otherwise.
  std::string error() const;

 private:
  void run();
  void write_one(IncomingSample& s);
  void open_next_file(uint64_t first_log_time);
  void close_file();

  RecordingOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<IncomingSample> queue_;
  uint64_t queued_bytes_ = 0;
  bool closing_ = false;
  std::thread thread_;

  // Writer thread state.
  std::unique_ptr<mcap::Writer> writer_;
  std::map<std::string, uint16_t> schema_ids_;   // type -> schema id in the current file
  std::map<std::string, uint16_t> channel_ids_;  // topic -> channel id in the current file
  std::map<std::string, uint32_t> sequences_;    // topic -> next sequence (across files)
  uint64_t file_start_time_ = 0;
  uint64_t last_flush_time_ = 0;
  uint64_t closed_files_bytes_ = 0;
  std::atomic<uint64_t> bytes_written_{0};
  int file_index_ = 0;

  std::vector<std::string> files_;
  std::map<std::string, TopicStats> stats_;
  uint64_t dropped_ = 0;
  std::string error_;
};

// The n-th file name of a recording: "run.mcap" -> "run_0003.mcap" when splitting.
std::string split_file_name(const std::string& output, int index);

}  // namespace milepost::record
