#include "milepost/record/replay.hpp"

#include <algorithm>
#include <limits>
#include <queue>
#include <set>
#include <stdexcept>

#include "milepost/record/recording.hpp"

namespace milepost::record {

std::string dds_type_of(const mcap::Channel& channel, const mcap::Schema* schema) {
  std::string type;
  QosSpec unused;
  if (parse_channel_metadata(channel.metadata, type, unused)) return type;
  if (schema == nullptr) return {};
  if (schema->encoding == "ros2msg" || schema->encoding == "ros2idl") {
    // pkg/msg/Name -> pkg::msg::dds_::Name_
    const auto a = schema->name.find('/');
    const auto b = schema->name.rfind('/');
    if (a == std::string::npos || a == b) return {};
    return schema->name.substr(0, a) + "::" + schema->name.substr(a + 1, b - a - 1) + "::dds_::" +
           schema->name.substr(b + 1) + "_";
  }
  std::string name = schema->name;
  for (size_t p; (p = name.find('/')) != std::string::npos;) name.replace(p, 1, "::");
  return name;
}

std::optional<int64_t> header_stamp_of(const std::vector<uint8_t>& d) {
  // Encapsulation (00 00: CDR big-endian, 00 01: little-endian), then int32 sec, uint32 nanosec.
  if (d.size() < 12 || d[0] != 0 || d[1] > 1) return std::nullopt;
  const bool little = d[1] == 1;
  auto u32 = [&](size_t at) {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(d[at + (little ? i : 3 - i)]) << (8 * i);
    return v;
  };
  const int64_t sec = static_cast<int32_t>(u32(4));
  const uint32_t nsec = u32(8);
  if (nsec >= 1000000000u) return std::nullopt;
  return sec * 1000000000LL + nsec;
}

std::pair<std::string, std::string> parse_remap(const std::string& text) {
  const auto p = text.find(":=");
  if (p == std::string::npos || p == 0 || p + 2 >= text.size()) {
    throw std::invalid_argument("remap '" + text + "' must look like /from:=/to");
  }
  return {text.substr(0, p), text.substr(p + 2)};
}

ReplaySource::ReplaySource(const std::vector<std::string>& files, ReplaySelection selection)
    : selection_(std::move(selection)) {
  if (files.empty()) throw std::invalid_argument("no recording given");
  const std::set<std::string> wanted(selection_.topics.begin(), selection_.topics.end());
  std::map<std::string, size_t> topic_index;
  first_ = std::numeric_limits<uint64_t>::max();
  uint64_t last = 0;
  for (const auto& path : files) {
    Open f;
    f.path = path;
    f.reader = std::make_unique<mcap::IndexedReader>(path);
    for (const auto& [id, ch] : f.reader->channels()) {
      if (!wanted.empty() && !wanted.count(ch.topic)) continue;
      const mcap::Schema* schema = nullptr;
      if (auto it = f.reader->schemas().find(ch.schema_id); it != f.reader->schemas().end()) schema = &it->second;
      ReplayTopic t;
      t.recorded_topic = ch.topic;
      auto r = selection_.remap.find(ch.topic);
      t.topic = r == selection_.remap.end() ? ch.topic : r->second;
      t.dds_type = dds_type_of(ch, schema);
      if (t.dds_type.empty()) {
        throw std::runtime_error(path + ": channel " + ch.topic + " names no DDS type (no dds_type metadata, no schema)");
      }
      std::string unused;
      if (!parse_channel_metadata(ch.metadata, unused, t.qos)) t.qos = QosSpec{true, false, 10};
      if (selection_.force_reliable) t.qos.reliable = true;
      auto existing = topic_index.find(t.topic);
      if (existing == topic_index.end()) {
        existing = topic_index.emplace(t.topic, topics_.size()).first;
        topics_.push_back(t);
      } else if (topics_[existing->second].dds_type != t.dds_type) {
        throw std::runtime_error(path + ": topic " + t.topic + " has type " + t.dds_type + " here and " +
                                 topics_[existing->second].dds_type + " in another file");
      }
      f.channel_to_topic[id] = existing->second;
    }
    if (const auto& st = f.reader->statistics(); st && st->message_count > 0) {
      first_ = std::min(first_, st->message_start_time);
      last = std::max(last, st->message_end_time);
    }
    files_.push_back(std::move(f));
  }
  if (first_ == std::numeric_limits<uint64_t>::max()) first_ = 0;
  start_ = first_ + static_cast<uint64_t>(selection_.start_offset_s * 1e9);
  end_ = selection_.duration_s > 0 ? start_ + static_cast<uint64_t>(selection_.duration_s * 1e9)
                                   : std::max(last, start_) + 1;
}

uint64_t ReplaySource::for_each(const std::function<bool(size_t, const mcap::Message&)>& publish) {
  mcap::ReadMessagesOptions o;
  o.start = start_;
  o.end = end_;
  for (const auto& t : topics_) o.topics.push_back(t.recorded_topic);
  // Files of one split recording follow each other in time: stream them one after the other,
  // chunk by chunk. Files that overlap in time are merged in memory.
  std::vector<size_t> order(files_.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto range = [&](size_t i) {
    const auto& st = files_[i].reader->statistics();
    return st ? std::make_pair(st->message_start_time, st->message_end_time) : std::make_pair(uint64_t{0}, uint64_t{0});
  };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return range(a).first < range(b).first; });
  bool overlap = false;
  for (size_t k = 1; k < order.size(); ++k) overlap = overlap || range(order[k]).first < range(order[k - 1]).second;

  uint64_t delivered = 0;
  if (!overlap) {
    bool go_on = true;
    for (size_t i : order) {
      if (!go_on) break;
      const auto& map = files_[i].channel_to_topic;
      files_[i].reader->read_messages(o, [&](const mcap::MessageView& v) {
        auto it = map.find(v.message.channel_id);
        if (it == map.end()) return true;
        go_on = publish(it->second, v.message);
        if (go_on) ++delivered;
        return go_on;
      });
    }
    return delivered;
  }
  struct Cursor {
    std::vector<mcap::Message> messages;
    size_t next = 0;
    size_t file = 0;
  };
  std::vector<Cursor> cursors;
  for (size_t i = 0; i < files_.size(); ++i) {
    Cursor c;
    c.file = i;
    c.messages = files_[i].reader->read_messages(o);
    cursors.push_back(std::move(c));
  }
  for (;;) {
    Cursor* best = nullptr;
    for (auto& c : cursors) {
      if (c.next >= c.messages.size()) continue;
      if (best == nullptr || c.messages[c.next].log_time < best->messages[best->next].log_time) best = &c;
    }
    if (best == nullptr) break;
    const mcap::Message& m = best->messages[best->next++];
    auto it = files_[best->file].channel_to_topic.find(m.channel_id);
    if (it == files_[best->file].channel_to_topic.end()) continue;
    if (!publish(it->second, m)) break;
    ++delivered;
  }
  return delivered;
}

}  // namespace milepost::record
