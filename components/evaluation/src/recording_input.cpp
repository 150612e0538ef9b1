#include "milepost/evaluation/recording_input.hpp"

#include <milepost/msg/eigen.hpp>

#include <milepost/msg/serialization.hpp>

#include <filesystem>
#include <functional>
#include <set>

#include "milepost/common/topics.hpp"
#include "milepost/mcap/indexed_reader.hpp"

namespace milepost::evaluation {
namespace {

std::unique_ptr<mcap::IndexedReader> open(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path + ": no such file");
  try {
    return std::make_unique<mcap::IndexedReader>(path);
  } catch (const std::exception& e) {
    throw InputError(path + ": not a readable MCAP file: " + e.what());
  }
}

// "milepost::msg::Pva", "milepost.msg.Pva" or "milepost/msg/Pva" -> "milepost::msg::Pva"
std::string canonical_type(std::string name) {
  for (const char* sep : {".", "/"}) {
    for (size_t at = name.find(sep); at != std::string::npos; at = name.find(sep)) name.replace(at, 1, "::");
  }
  return name;
}

// The type the channels of `topic` carry; InputError when the topic is missing or its channels
// disagree.
std::string topic_type(const mcap::IndexedReader& reader, const std::string& path, const std::string& topic) {
  std::set<std::string> types;
  std::set<std::string> topics;
  for (const auto& [id, channel] : reader.channels()) {
    topics.insert(channel.topic);
    if (channel.topic != topic) continue;
    if (channel.message_encoding != "cdr") {
      throw InputError(path + ": topic " + topic + " has message encoding '" + channel.message_encoding +
                       "', expected cdr");
    }
    std::string type;
    auto schema = reader.schemas().find(channel.schema_id);
    if (channel.schema_id != 0 && schema != reader.schemas().end()) {
      type = schema->second.name;
    } else if (auto meta = channel.metadata.find("dds_type"); meta != channel.metadata.end()) {
      type = meta->second;
    } else if (const TopicSpec* spec = find_topic(topic)) {
      type = spec->type;
    } else {
      throw InputError(path + ": topic " + topic + " has no schema and no dds_type, so its type is unknown");
    }
    types.insert(canonical_type(type));
  }
  if (types.empty()) {
    std::string list;
    for (const std::string& t : topics) list += (list.empty() ? "" : ", ") + t;
    throw InputError(path + ": no topic " + topic + " (topics: " + (list.empty() ? "none" : list) + ")");
  }
  if (types.size() > 1) throw InputError(path + ": topic " + topic + " is recorded with more than one type");
  return *types.begin();
}

void for_each_payload(mcap::IndexedReader& reader, const std::string& path, const std::string& topic,
                      const std::function<void(const mcap::Bytes&)>& on_payload) {
  mcap::ReadMessagesOptions opt;
  opt.topics = {topic};
  try {
    reader.read_messages(opt, [&](const mcap::MessageView& v) {
      on_payload(v.message.data);
      return true;
    });
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path + ": " + e.what());
  }
}

template <typename M>
void decode(const mcap::Bytes& data, M& out, const std::string& path, const std::string& topic) {
  try {
    msg::deserialize(data, out, "a message");
  } catch (const std::exception& e) {
    throw InputError(path + ": topic " + topic + ": cannot decode a " + std::string(msg::TypeSupport<M>::name) + " (" + e.what() + ")");
  }
}

template <typename M>
std::vector<EstimateSample> decode_estimates(mcap::IndexedReader& reader, const std::string& path,
                                             const std::string& topic) {
  std::vector<EstimateSample> out;
  M m;
  for_each_payload(reader, path, topic, [&](const mcap::Bytes& data) {
    decode(data, m, path, topic);
    out.push_back(from_message(m));
  });
  return out;
}

}  // namespace

std::vector<TruthSample> read_truth(const std::string& path, const std::string& topic) {
  auto reader = open(path);
  const std::string type = topic_type(*reader, path, topic);
  if (type != "milepost::msg::GroundTruth") {
    throw InputError(path + ": topic " + topic + " carries " + type + ", expected milepost::msg::GroundTruth");
  }
  std::vector<TruthSample> out;
  msg::GroundTruth gt;
  for_each_payload(*reader, path, topic, [&](const mcap::Bytes& data) {
    decode(data, gt, path, topic);
    TruthSample s;
    s.stamp = from_msg_time(gt.header().stamp());
    s.position = msg::to_eigen(gt.pose().position());
    s.orientation = msg::to_eigen(gt.pose().orientation());
    s.odometer = gt.odometer();
    out.push_back(s);
  });
  if (out.empty()) throw InputError(path + ": topic " + topic + " has no messages");
  return out;
}

EstimateStream read_estimates(const std::string& path, const std::string& topic) {
  auto reader = open(path);
  const std::string type = topic_type(*reader, path, topic);
  EstimateStream out;
  if (type == type_name(EstimateType::LidarPose)) {
    out.type = EstimateType::LidarPose;
    out.samples = decode_estimates<msg::LidarPose>(*reader, path, topic);
  } else if (type == type_name(EstimateType::Pva)) {
    out.type = EstimateType::Pva;
    out.samples = decode_estimates<msg::Pva>(*reader, path, topic);
  } else if (type == type_name(EstimateType::LocalizationOutput)) {
    out.type = EstimateType::LocalizationOutput;
    out.samples = decode_estimates<msg::LocalizationOutput>(*reader, path, topic);
  } else {
    throw InputError(path + ": topic " + topic + " carries " + type +
                     ", expected milepost::msg::LidarPose, milepost::msg::Pva or milepost::msg::LocalizationOutput");
  }
  if (out.samples.empty()) throw InputError(path + ": topic " + topic + " has no messages");
  return out;
}

}  // namespace milepost::evaluation
