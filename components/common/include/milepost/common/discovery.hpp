#pragma once
// What the DDS graph holds, learned from the built-in discovery topics: every writer and reader
// with its topic, type and QoS. Tools that take any topic (topic list/echo/hz/bw, the recorder)
// learn type names here.
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace milepost {

struct EndpointInfo {
  std::string topic;
  std::string type;
  bool is_writer = false;
  bool reliable = false;
  bool transient_local = false;
  std::string guid;
};

class GraphObserver : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  // Endpoints of this participant are left out (set once the participant exists).
  void set_self(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix);

  std::vector<EndpointInfo> endpoints() const;
  // Type name of the first writer seen on `topic`.
  std::optional<std::string> writer_type(const std::string& topic) const;
  // Waits until a writer on `topic` is known; nullopt after `timeout`.
  std::optional<std::string> wait_for_writer(const std::string& topic,
                                             std::chrono::milliseconds timeout) const;
  // Called on a DDS thread for each newly discovered writer.
  void on_new_writer(std::function<void(const EndpointInfo&)> callback);

  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override;

 private:
  void update(const std::string& key, const eprosima::fastrtps::rtps::GuidPrefix_t& prefix,
              std::optional<EndpointInfo> info);

  mutable std::mutex mutex_;
  std::optional<eprosima::fastrtps::rtps::GuidPrefix_t> self_;
  std::map<std::string, EndpointInfo> endpoints_;
  std::function<void(const EndpointInfo&)> on_new_writer_;
};

}  // namespace milepost
