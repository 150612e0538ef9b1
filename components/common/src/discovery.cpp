#include "milepost/common/discovery.hpp"

#include <sstream>
#include <thread>

namespace milepost {

namespace rtps = eprosima::fastrtps::rtps;
namespace dds = eprosima::fastdds::dds;

namespace {
std::string guid_text(const rtps::GUID_t& guid) {
  std::ostringstream o;
  o << guid;
  return o.str();
}
}  // namespace

void GraphObserver::set_self(const rtps::GuidPrefix_t& prefix) {
  std::lock_guard<std::mutex> lock(mutex_);
  self_ = prefix;
  std::string own = guid_text(rtps::GUID_t(prefix, rtps::EntityId_t()));
  own = own.substr(0, own.find('|') + 1);
  for (auto it = endpoints_.begin(); it != endpoints_.end();) {
    it = it->first.compare(0, own.size(), own) == 0 ? endpoints_.erase(it) : std::next(it);
  }
}

void GraphObserver::update(const std::string& key, const rtps::GuidPrefix_t& prefix,
                           std::optional<EndpointInfo> info) {
  std::function<void(const EndpointInfo&)> callback;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (self_ && *self_ == prefix) return;
    if (!info) {
      endpoints_.erase(key);
      return;
    }
    const bool is_new = endpoints_.find(key) == endpoints_.end();
    endpoints_[key] = *info;
    if (is_new && info->is_writer) callback = on_new_writer_;
  }
  if (callback) callback(*info);
}

namespace {
// Writer and reader proxies carry the same fields under the same names.
template <typename ProxyData>
EndpointInfo endpoint_of(const ProxyData& d, bool is_writer, const std::string& key) {
  EndpointInfo e;
  e.topic = d.topicName().to_string();
  e.type = d.typeName().to_string();
  e.is_writer = is_writer;
  e.reliable = d.m_qos.m_reliability.kind == dds::RELIABLE_RELIABILITY_QOS;
  e.transient_local = d.m_qos.m_durability.kind != dds::VOLATILE_DURABILITY_QOS;
  e.guid = key;
  return e;
}
}  // namespace

void GraphObserver::on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) {
  const auto& d = info.info;
  const std::string key = guid_text(d.guid());
  const bool removed = info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER;
  update(key, d.guid().guidPrefix, removed ? std::nullopt : std::optional(endpoint_of(d, true, key)));
}

void GraphObserver::on_subscriber_discovery(dds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) {
  const auto& d = info.info;
  const std::string key = guid_text(d.guid());
  const bool removed = info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER;
  update(key, d.guid().guidPrefix, removed ? std::nullopt : std::optional(endpoint_of(d, false, key)));
}

std::vector<EndpointInfo> GraphObserver::endpoints() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<EndpointInfo> out;
  for (const auto& [k, v] : endpoints_) out.push_back(v);
  return out;
}

std::optional<std::string> GraphObserver::writer_type(const std::string& topic) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [k, v] : endpoints_) {
    if (v.is_writer && v.topic == topic) return v.type;
  }
  return std::nullopt;
}

std::optional<std::string> GraphObserver::wait_for_writer(const std::string& topic,
                                                          std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (auto t = writer_type(topic)) return t;
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void GraphObserver::on_new_writer(std::function<void(const EndpointInfo&)> callback) {
  std::lock_guard<std::mutex> lock(mutex_);
  on_new_writer_ = std::move(callback);
}

}  // namespace milepost
