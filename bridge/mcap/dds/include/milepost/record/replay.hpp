#pragma once
// What a replay publishes: the channels of one or more MCAP files, each mapped to a DDS topic
// (after remapping), type and QoS, and the messages in log-time order. Timing is the caller's:
// it waits until (log_time - first log_time) / rate has passed, then publishes.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "milepost/common/qos.hpp"
#include "milepost/mcap/indexed_reader.hpp"

namespace milepost::record {

struct ReplayTopic {
  std::string recorded_topic;
  std::string topic;  // after remapping
  std::string dds_type;
  QosSpec qos;
};

struct ReplaySelection {
  std::vector<std::string> topics;              // recorded names; empty: every topic
  std::map<std::string, std::string> remap;     // recorded name -> published name
  double start_offset_s = 0.0;                  // from the first message of all files
  double duration_s = 0.0;                      // 0: to the end
  bool force_reliable = false;                  // every writer reliable, whatever was recorded
};

// The DDS type a channel is published under: its recorded dds_type, else its schema name
// (ROS 2 "pkg/msg/Name" becomes "pkg::msg::dds_::Name_"). Empty when neither says.
std::string dds_type_of(const mcap::Channel& channel, const mcap::Schema* schema);

// The header stamp of a serialized milepost message (every type begins with a Header, whose
// first field is the stamp), in ns; nullopt when the bytes are too short or not XCDR1.
std::optional<int64_t> header_stamp_of(const std::vector<uint8_t>& serialized);

// "from:=to" -> {from, to}; throws std::invalid_argument for anything else.
std::pair<std::string, std::string> parse_remap(const std::string& text);

class ReplaySource {
 public:
  // Opens every file (throws mcap::FormatError / std::runtime_error naming the file).
  ReplaySource(const std::vector<std::string>& files, ReplaySelection selection);

  const std::vector<ReplayTopic>& topics() const { return topics_; }
  uint64_t first_log_time() const { return first_; }
  uint64_t start_time() const { return start_; }
  uint64_t end_time() const { return end_; }  // exclusive
  // Calls `publish(topic index, message)` for every selected message in log-time order across
  // files; stops early when it returns false. Returns the count delivered.
  uint64_t for_each(const std::function<bool(size_t, const mcap::Message&)>& publish);

 private:
  struct Open {
    std::string path;
    std::unique_ptr<mcap::IndexedReader> reader;
    std::map<uint16_t, size_t> channel_to_topic;
  };
  std::vector<Open> files_;
  std::vector<ReplayTopic> topics_;
  ReplaySelection selection_;
  uint64_t first_ = 0, start_ = 0, end_ = 0;
};

}  // namespace milepost::record
