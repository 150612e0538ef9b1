#include "milepost/common/node.hpp"

#include <unistd.h>

#include <chrono>
#include <stdexcept>

#include "milepost/common/domain.hpp"
#include "milepost/common/log.hpp"
#include "milepost/common/memory.hpp"
#include "milepost/common/shutdown.hpp"

namespace milepost {

namespace dds = eprosima::fastdds::dds;

Node::Node(std::string name, NodeOptions options)
    : name_(std::move(name)), started_(std::chrono::steady_clock::now()) {
  keep_large_blocks_in_heap();
  const int domain = resolve_domain_id(options.domain_id);
  participant_ = std::make_unique<Participant>(name_, domain, options.profile_file, options.listener);
  if (options.heartbeat) {
    diagnostics_ = advertise<msg::Diagnostics>("/diagnostics", QosPreset::State);
    every(options.heartbeat_period_s, [this] { publish_heartbeat(); });
  }
  shutdown_id_ = shutdown::on_stop([this] { executor_.stop(); });
}

Node::~Node() {
  shutdown::remove(shutdown_id_);
  executor_.stop();
  // Readers go first so no listener runs while the subscriptions are destroyed.
  participant_.reset();
  keep_alive_.clear();
}

dds::DataWriter* Node::create_writer(const std::string& topic, dds::TypeSupport type,
                                     const QosSpec& preset) {
  dds::Topic* t = participant_->topic(topic, type);
  auto* pub = participant_->publisher();
  dds::DataWriter* writer = pub->create_datawriter(t, writer_qos(preset, pub->get_default_datawriter_qos()));
  if (writer == nullptr) throw std::runtime_error("cannot create a writer for " + topic);
  return writer;
}

dds::DataReader* Node::create_reader(const std::string& topic, dds::TypeSupport type,
                                     const QosSpec& preset, dds::DataReaderListener* listener) {
  dds::Topic* t = participant_->topic(topic, type);
  auto* sub = participant_->subscriber();
  dds::DataReader* reader = sub->create_datareader(
      t, reader_qos(preset, sub->get_default_datareader_qos()), listener,
      dds::StatusMask::data_available());
  if (reader == nullptr) throw std::runtime_error("cannot create a reader for " + topic);
  return reader;
}

namespace {
// The type support this participant registered under `type_name` when it is generated code
// (not raw): one name has one type support per participant, so raw endpoints on such a type
// convert between bytes and the generated type.
dds::TypeSupport typed_support(dds::DomainParticipant* participant, const std::string& type_name) {
  dds::TypeSupport t = participant->find_type(type_name);
  if (t.empty() || dynamic_cast<RawPubSubType*>(t.get()) != nullptr) return dds::TypeSupport();
  return t;
}
}  // namespace

std::shared_ptr<Publisher<RawSample>> Node::advertise_raw(const std::string& topic,
                                                          const std::string& type_name,
                                                          const QosSpec& qos) {
  dds::TypeSupport typed = typed_support(participant_->get(), type_name);
  if (typed.empty()) {
    return make_publisher<RawSample>(topic, dds::TypeSupport(new RawPubSubType(type_name)), qos);
  }
  auto hook = [typed](dds::DataWriter* writer, const RawSample& s) mutable {
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(s.data.size()));
    std::copy(s.data.begin(), s.data.end(), payload.data);
    payload.length = static_cast<uint32_t>(s.data.size());
    void* obj = typed->createData();
    const bool ok = typed->deserialize(&payload, obj) && writer->write(obj);
    typed->deleteData(obj);
    return ok;
  };
  return make_publisher<RawSample>(topic, typed, qos, hook);
}

std::shared_ptr<Subscription<RawSample>> Node::subscribe_raw(
    const std::string& topic, const std::string& type_name, const QosSpec& qos,
    std::function<void(const RawSample&, const ReceiveInfo&)> callback, size_t max_pending) {
  dds::TypeSupport typed = typed_support(participant_->get(), type_name);
  if (typed.empty()) {
    return make_subscription<RawSample>(topic, dds::TypeSupport(new RawPubSubType(type_name)), qos,
                                        std::move(callback), max_pending);
  }
  auto take = [typed](dds::DataReader* reader, RawSample& s, dds::SampleInfo& info) mutable {
    void* obj = typed->createData();
    auto rc = reader->take_next_sample(obj, &info);
    if (rc == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK && info.valid_data) {
      eprosima::fastrtps::rtps::SerializedPayload_t payload(typed->getSerializedSizeProvider(obj)());
      if (typed->serialize(obj, &payload)) {
        s.data.assign(payload.data, payload.data + payload.length);
      } else {
        info.valid_data = false;
      }
    }
    typed->deleteData(obj);
    return rc;
  };
  return make_subscription<RawSample>(topic, typed, qos, std::move(callback), max_pending, take);
}

int Node::every(double period_s, Executor::Task task) {
  if (!(period_s > 0.0)) throw std::invalid_argument("timer period must be positive");
  return executor_.add_timer(
      std::chrono::nanoseconds(static_cast<int64_t>(period_s * 1e9)), std::move(task));
}

Counter& Node::counter(const std::string& key) {
  std::lock_guard<std::mutex> lock(state_mutex_);
  auto& slot = counters_[key];
  if (!slot) slot = std::make_unique<Counter>(0);
  return *slot;
}

std::map<std::string, int64_t> Node::counters() const {
  std::lock_guard<std::mutex> lock(state_mutex_);
  std::map<std::string, int64_t> out;
  for (const auto& [k, v] : counters_) out[k] = v->load();
  return out;
}

void Node::set_health(msg::DiagnosticLevel level, const std::string& message) {
  std::lock_guard<std::mutex> lock(state_mutex_);
  level_ = level;
  health_message_ = message;
}

void Node::set_value(const std::string& key, const std::string& value) {
  std::lock_guard<std::mutex> lock(state_mutex_);
  values_[key] = value;
}

void Node::publish_heartbeat() {
  msg::Diagnostics d;
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  d.header().stamp(to_msg_time(std::chrono::duration_cast<std::chrono::nanoseconds>(now).count()));
  d.header().frame_id("");
  d.header().seq(heartbeat_seq_++);
  d.component_name(name_);
  char host[256] = {0};
  gethostname(host, sizeof(host) - 1);
  d.hostname(host);
  d.pid(static_cast<uint32_t>(getpid()));
  d.uptime_s(std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count());
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    d.level(level_);
    d.message(health_message_);
    for (const auto& [k, v] : counters_) {
      msg::Counter c;
      c.key(k);
      c.value(v->load());
      d.counters().push_back(c);
    }
    for (const auto& [k, v] : values_) {
      msg::KeyValue kv;
      kv.key(k);
      kv.value(v);
      d.values().push_back(kv);
    }
  }
  diagnostics_->publish(d);
}

void Node::spin() {
  LOG_INFO << "running on domain " << domain_id();
  executor_.run();
  LOG_INFO << "stopping";
}

void Node::stop() { executor_.stop(); }

}  // namespace milepost

#include "milepost/common/node_main.hpp"

namespace milepost::detail {

void add_node_options(cli::ArgParser& args) {
  args.option("config", "FILE", "YAML configuration file");
  args.option("name", "NAME", "node name on /diagnostics and in the log");
  args.option("set", "KEY=VALUE", "override one configuration key (repeatable)", std::nullopt, true);
  args.flag("print-config", "print the effective configuration and exit");
  args.option("domain", "N", "DDS domain id (overrides MILEPOST_DOMAIN_ID / ROS_DOMAIN_ID)");
  args.option("log-level", "LEVEL", "debug, info, warn, error or off (or MILEPOST_LOG_LEVEL)");
}

std::optional<int> apply_node_options(const cli::ArgParser& args) {
  std::string level_text;
  if (auto l = args.get_optional("log-level")) {
    level_text = *l;
  } else if (const char* env = std::getenv("MILEPOST_LOG_LEVEL"); env != nullptr && *env) {
    level_text = env;
  }
  if (!level_text.empty()) {
    log::Level level;
    if (!log::parse_level(level_text, level)) {
      throw cli::UsageError("log level '" + level_text + "': allowed debug, info, warn, error, off");
    }
    log::set_level(level);
  }
  if (auto d = args.get_optional("domain")) {
    return static_cast<int>(cli::parse_int(*d, "--domain"));
  }
  return std::nullopt;
}

}  // namespace milepost::detail
