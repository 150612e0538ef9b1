#pragma once
// Writes messages of the contract's topics straight to MCAP, in the caller's order, with the
// recorder's schemas, channel metadata and file options: a file made offline (a simulated drive,
// the offline runner's outputs) reads exactly like one milepost-record wrote. Single-threaded and
// deterministic: the same calls give the same bytes.
#include <milepost/msg/serialization.hpp>

#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "milepost/common/time.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/mcap/writer.hpp"
#include "milepost/record/recording.hpp"

namespace milepost::record {

class ContractWriter {
 public:
  explicit ContractWriter(const std::string& path) {
    mcap::WriterOptions wo;
    wo.profile = "";
    wo.library = "milepost-record";
    const RecordingOptions defaults;
    wo.compression = defaults.compression;
    wo.chunk_size = defaults.chunk_size;
    writer_ = std::make_unique<mcap::Writer>(path, wo);
  }

  // log_time = publish_time = t. Throws std::logic_error for a topic outside the contract.
  template <typename T>
  void write(const std::string& topic, TimeNs t, const T& sample) {
    mcap::Message m;
    m.channel_id = channel(topic);
    m.sequence = sequences_[topic]++;
    m.log_time = static_cast<mcap::Timestamp>(t);
    m.publish_time = static_cast<mcap::Timestamp>(t);
    m.data = msg::serialize(sample);
    writer_->write(m);
  }

  // Closes the file (summary, footer); returns its size.
  uint64_t close() {
    writer_->close();
    return writer_->position();
  }

 private:
  uint16_t channel(const std::string& topic) {
    auto it = channels_.find(topic);
    if (it != channels_.end()) return it->second;
    const TopicSpec* spec = find_topic(topic);
    if (spec == nullptr) throw std::logic_error(topic + " is not a topic of the contract");
    uint16_t schema_id = 0;
    auto sc = schemas_.find(spec->type);
    if (sc != schemas_.end()) {
      schema_id = sc->second;
    } else {
      const SchemaChoice choice = schema_for_type(spec->type);
      if (choice.known) {
        schema_id = writer_->add_schema(choice.name, choice.encoding, mcap::Bytes(choice.text.begin(), choice.text.end()));
      }
      schemas_[spec->type] = schema_id;
    }
    const uint16_t id = writer_->add_channel(schema_id, topic, "cdr", channel_metadata(spec->type, qos_spec(spec->qos)));
    channels_[topic] = id;
    return id;
  }

  std::unique_ptr<mcap::Writer> writer_;
  std::map<std::string, uint16_t> schemas_, channels_;
  std::map<std::string, uint32_t> sequences_;
};

}  // namespace milepost::record
