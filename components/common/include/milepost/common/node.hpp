#pragma once
// A milepost node: one DDS participant, typed publishers and subscriptions whose callbacks run on
// the node's single-threaded executor, counters, and a /diagnostics heartbeat.
//
//   Node node("eskf");
//   auto out = node.advertise<msg::Pva>("/localization/eskf", QosPreset::State);
//   node.subscribe<msg::Imu>("/sensors/imu", QosPreset::Sensor,
//                            [&](const msg::Imu& imu) { out->publish(filter.step(imu)); });
//   node.spin();  // until SIGINT/SIGTERM
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <milepost/msg/pubsub_types.hpp>

#include "milepost/common/executor.hpp"
#include "milepost/common/participant.hpp"
#include "milepost/common/dds_qos.hpp"
#include "milepost/common/raw_topic.hpp"
#include "milepost/common/time.hpp"

namespace milepost {

// Times a sample carried and arrived with (wall clock, ns since the epoch).
struct ReceiveInfo {
  int64_t source_timestamp_ns = 0;
  int64_t reception_timestamp_ns = 0;
};

template <typename T>
class Publisher {
 public:
  // How a sample reaches the writer; by default as it is. A raw publisher on a type this
  // participant already knows as generated code converts the bytes to that type first.
  using WriteHook = std::function<bool(eprosima::fastdds::dds::DataWriter*, const T&)>;

  Publisher(eprosima::fastdds::dds::DataWriter* writer, std::string topic, WriteHook hook = {})
      : writer_(writer), topic_(std::move(topic)), hook_(std::move(hook)) {}

  // Non-blocking for best-effort; a reliable writer may block briefly when readers lag.
  bool publish(const T& sample) {
    const bool ok = hook_ ? hook_(writer_, sample) : writer_->write(const_cast<T*>(&sample));
    (ok ? published_ : failed_).fetch_add(1, std::memory_order_relaxed);
    return ok;
  }
  size_t matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus status;
    writer_->get_publication_matched_status(status);
    return static_cast<size_t>(status.current_count);
  }
  bool wait_for_subscribers(size_t count, std::chrono::milliseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (matched() < count) {
      if (std::chrono::steady_clock::now() >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }
  uint64_t published() const { return published_; }
  uint64_t failed() const { return failed_; }
  const std::string& topic() const { return topic_; }
  eprosima::fastdds::dds::DataWriter* writer() const { return writer_; }

 private:
  eprosima::fastdds::dds::DataWriter* writer_;
  std::string topic_;
  WriteHook hook_;
  std::atomic<uint64_t> published_{0}, failed_{0};
};

// Takes samples on the DDS thread and hands them to the executor. At most `max_pending` samples
// wait per subscription; when the node falls behind, the oldest is dropped and counted.
template <typename T>
class Subscription : public eprosima::fastdds::dds::DataReaderListener,
                     public std::enable_shared_from_this<Subscription<T>> {
 public:
  using Callback = std::function<void(const T&, const ReceiveInfo&)>;
  // How a sample is taken from the reader; by default straight into T. A raw subscription on a
  // type this participant already knows as generated code takes it typed and serializes it.
  using TakeHook = std::function<eprosima::fastrtps::types::ReturnCode_t(
      eprosima::fastdds::dds::DataReader*, T&, eprosima::fastdds::dds::SampleInfo&)>;

  Subscription(Executor& executor, std::string topic, Callback callback, size_t max_pending,
               TakeHook take = {})
      : executor_(executor),
        topic_(std::move(topic)),
        callback_(std::move(callback)),
        take_(std::move(take)),
        max_pending_(max_pending == 0 ? 1 : max_pending) {}

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    for (;;) {
      std::shared_ptr<T> sample = reuse_or_new();
      eprosima::fastdds::dds::SampleInfo info;
      const auto rc = take_ ? take_(reader, *sample, info) : reader->take_next_sample(sample.get(), &info);
      if (rc != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        break;
      }
      if (!info.valid_data) {
        recycle(std::move(sample));
        continue;
      }
      ReceiveInfo ri;
      ri.source_timestamp_ns = info.source_timestamp.to_ns();
      ri.reception_timestamp_ns = info.reception_timestamp.to_ns();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (pending_.size() >= max_pending_) {
          pending_.pop_front();
          dropped_.fetch_add(1, std::memory_order_relaxed);
        }
        pending_.push_back({std::move(sample), ri});
      }
      received_.fetch_add(1, std::memory_order_relaxed);
      std::weak_ptr<Subscription> weak = this->weak_from_this();
      executor_.post([weak] {
        if (auto self = weak.lock()) self->dispatch_one();
      });
    }
  }

  uint64_t received() const { return received_; }
  uint64_t dropped() const { return dropped_; }
  const std::string& topic() const { return topic_; }
  eprosima::fastdds::dds::DataReader* reader() const { return reader_; }
  void set_reader(eprosima::fastdds::dds::DataReader* reader) { reader_ = reader; }
  size_t matched() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus status;
    reader_->get_subscription_matched_status(status);
    return static_cast<size_t>(status.current_count);
  }

 private:
  struct Pending {
    std::shared_ptr<T> sample;
    ReceiveInfo info;
  };
  void dispatch_one() {
    Pending p;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (pending_.empty()) return;  // its sample was dropped for a newer one
      p = std::move(pending_.front());
      pending_.pop_front();
    }
    callback_(*p.sample, p.info);
    recycle(std::move(p.sample));
  }

  // Samples are reused once the callback is done with them: deserializing into a sample whose
  // sequences already have capacity costs no allocation (and no page faults for large clouds).
  std::shared_ptr<T> reuse_or_new() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!spare_.empty()) {
        auto s = std::move(spare_.back());
        spare_.pop_back();
        return s;
      }
    }
    return std::make_shared<T>();
  }
  void recycle(std::shared_ptr<T> sample) {
    if (sample.use_count() != 1) return;  // the callback kept it
    std::lock_guard<std::mutex> lock(mutex_);
    if (spare_.size() < kMaxSpare) spare_.push_back(std::move(sample));
  }
  static constexpr size_t kMaxSpare = 4;

  Executor& executor_;
  std::string topic_;
  Callback callback_;
  TakeHook take_;
  size_t max_pending_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::mutex mutex_;
  std::deque<Pending> pending_;
  std::vector<std::shared_ptr<T>> spare_;
  std::atomic<uint64_t> received_{0}, dropped_{0};
};

struct NodeOptions {
  std::optional<int> domain_id;  // default: MILEPOST_DOMAIN_ID, ROS_DOMAIN_ID, 0
  std::string profile_file;      // default: dds_profile_path()
  bool heartbeat = true;         // publish /diagnostics
  double heartbeat_period_s = 1.0;
  eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr;
};

using Counter = std::atomic<int64_t>;

class Node {
 public:
  explicit Node(std::string name, NodeOptions options = {});
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  template <typename T>
  std::shared_ptr<Publisher<T>> advertise(const std::string& topic, QosPreset preset) {
    using PubSub = typename msg::DdsTypeSupport<T>::PubSubType;
    return make_publisher<T>(topic, eprosima::fastdds::dds::TypeSupport(new PubSub()), preset);
  }
  std::shared_ptr<Publisher<RawSample>> advertise_raw(const std::string& topic,
                                                      const std::string& type_name,
                                                      const QosSpec& qos);
  // max_pending = 0: the preset's history depth.
  template <typename T>
  std::shared_ptr<Subscription<T>> subscribe(const std::string& topic, QosPreset preset,
                                             std::function<void(const T&)> callback,
                                             size_t max_pending = 0) {
    return subscribe_with_info<T>(
        topic, preset, [cb = std::move(callback)](const T& s, const ReceiveInfo&) { cb(s); },
        max_pending);
  }
  template <typename T>
  std::shared_ptr<Subscription<T>> subscribe_with_info(
      const std::string& topic, QosPreset preset,
      std::function<void(const T&, const ReceiveInfo&)> callback, size_t max_pending = 0) {
    using PubSub = typename msg::DdsTypeSupport<T>::PubSubType;
    return make_subscription<T>(topic, eprosima::fastdds::dds::TypeSupport(new PubSub()), preset,
                                std::move(callback), max_pending);
  }
  std::shared_ptr<Subscription<RawSample>> subscribe_raw(
      const std::string& topic, const std::string& type_name, const QosSpec& qos,
      std::function<void(const RawSample&, const ReceiveInfo&)> callback, size_t max_pending = 0);

  // A periodic task on the executor thread.
  int every(double period_s, Executor::Task task);

  // A named monotonic counter reported on /diagnostics (thread-safe, stable address).
  Counter& counter(const std::string& key);
  std::map<std::string, int64_t> counters() const;
  // Health reported on /diagnostics (DIAG_OK, DIAG_WARN, DIAG_ERROR).
  void set_health(msg::DiagnosticLevel level, const std::string& message);
  void set_value(const std::string& key, const std::string& value);

  // Runs the executor until SIGINT/SIGTERM (shutdown::install() must have run) or stop().
  void spin();
  void stop();
  Executor& executor() { return executor_; }
  Participant& participant() { return *participant_; }
  const std::string& name() const { return name_; }
  int domain_id() const { return participant_->domain_id(); }

 private:
  template <typename T>
  std::shared_ptr<Publisher<T>> make_publisher(const std::string& topic,
                                               eprosima::fastdds::dds::TypeSupport type,
                                               QosPreset preset) {
    return make_publisher<T>(topic, std::move(type), qos_spec(preset));
  }
  template <typename T>
  std::shared_ptr<Publisher<T>> make_publisher(const std::string& topic,
                                               eprosima::fastdds::dds::TypeSupport type,
                                               const QosSpec& qos,
                                               typename Publisher<T>::WriteHook hook = {}) {
    auto* writer = create_writer(topic, type, qos);
    return std::make_shared<Publisher<T>>(writer, topic, std::move(hook));
  }
  template <typename T>
  std::shared_ptr<Subscription<T>> make_subscription(
      const std::string& topic, eprosima::fastdds::dds::TypeSupport type, QosPreset preset,
      typename Subscription<T>::Callback callback, size_t max_pending) {
    return make_subscription<T>(topic, std::move(type), qos_spec(preset), std::move(callback),
                                max_pending);
  }
  template <typename T>
  std::shared_ptr<Subscription<T>> make_subscription(
      const std::string& topic, eprosima::fastdds::dds::TypeSupport type, const QosSpec& qos,
      typename Subscription<T>::Callback callback, size_t max_pending,
      typename Subscription<T>::TakeHook take = {}) {
    if (max_pending == 0) max_pending = static_cast<size_t>(qos.depth);
    auto sub = std::make_shared<Subscription<T>>(executor_, topic, std::move(callback), max_pending,
                                                 std::move(take));
    sub->set_reader(create_reader(topic, type, qos, sub.get()));
    keep_alive_.push_back(sub);
    return sub;
  }
  eprosima::fastdds::dds::DataWriter* create_writer(const std::string& topic,
                                                    eprosima::fastdds::dds::TypeSupport type,
                                                    const QosSpec& qos);
  eprosima::fastdds::dds::DataReader* create_reader(const std::string& topic,
                                                    eprosima::fastdds::dds::TypeSupport type,
                                                    const QosSpec& qos,
                                                    eprosima::fastdds::dds::DataReaderListener* l);
  void publish_heartbeat();

  std::string name_;
  Executor executor_;
  std::unique_ptr<Participant> participant_;
  std::vector<std::shared_ptr<void>> keep_alive_;
  std::shared_ptr<Publisher<msg::Diagnostics>> diagnostics_;
  mutable std::mutex state_mutex_;
  std::map<std::string, std::unique_ptr<Counter>> counters_;
  std::map<std::string, std::string> values_;
  msg::DiagnosticLevel level_ = msg::DIAG_OK;
  std::string health_message_ = "running";
  uint64_t heartbeat_seq_ = 0;
  std::chrono::steady_clock::time_point started_;
  int shutdown_id_ = 0;
};

}  // namespace milepost
