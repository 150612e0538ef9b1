// milepost-replay: publishes recorded topics with their recorded timing, under their recorded
// types and QoS, with no per-type code. Exits 0 at the end of the recording, so it can be the
// required process of a launch graph.
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <iomanip>
#include <mutex>
#include <set>
#include <thread>

#include "milepost/common/node_main.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/record/replay.hpp"

namespace milepost::record {
namespace {

struct ReplayConfig {
  double rate = 1.0;  // 0: as fast as the subscribers keep up
  double start_offset_s = 0.0;
  double duration_s = 0.0;
  std::vector<std::string> topics;
  std::vector<std::string> remap;
  bool loop = false;
  bool wait_for_subscribers = false;
  double wait_timeout_s = 30.0;
  double start_delay_s = 0.0;
  std::string qos = "recorded";
  double progress_period_s = 5.0;
  // Pacing: each message of pace_topic waits for its answer (a sample with its header stamp) on
  // pace_response_topic before anything recorded pace_hold_s or more after it is played, and the
  // clock then resumes where it stopped. The downstream then sees the same inputs in the same
  // order whatever the machine's speed: a replay that reproduces an offline run.
  std::string pace_topic;
  std::string pace_response_topic = "/localization/lidar_pose";
  double pace_hold_s = 0.05;
  double pace_timeout_s = 10.0;

  static void describe(config::Schema<ReplayConfig>& s) {
    s.field("rate", &ReplayConfig::rate, "playback rate (1 = recorded timing; 0 = as fast as subscribers keep up)")
        .range(0.0, 1000.0);
    s.field("start_offset_s", &ReplayConfig::start_offset_s, "skip this much of the recording").range(0.0, 1e9);
    s.field("duration_s", &ReplayConfig::duration_s, "play this much (0: to the end)").range(0.0, 1e9);
    s.field("topics", &ReplayConfig::topics, "recorded topics to play; empty: all");
    s.field("remap", &ReplayConfig::remap, "list of /from:=/to").check(
        [](const std::vector<std::string>& v) -> std::string {
          for (const auto& r : v) {
            try {
              parse_remap(r);
            } catch (const std::exception& e) {
              return e.what();
            }
          }
          return {};
        },
        "/from:=/to entries");
    s.field("loop", &ReplayConfig::loop, "start again at the end");
    s.field("wait_for_subscribers", &ReplayConfig::wait_for_subscribers, "start once every topic has a subscriber");
    s.field("wait_timeout_s", &ReplayConfig::wait_timeout_s, "give up waiting for subscribers after this long").range(0.1, 1e6);
    s.field("start_delay_s", &ReplayConfig::start_delay_s,
            "pause before the first message (with wait_for_subscribers at least 0.5 s)")
        .range(0.0, 3600.0);
    s.field("qos", &ReplayConfig::qos, "writer QoS: as recorded, or reliable for every topic").one_of({"recorded", "reliable"});
    s.field("progress_period_s", &ReplayConfig::progress_period_s, "progress line period").range(0.1, 3600.0);
    s.field("pace_topic", &ReplayConfig::pace_topic,
            "recorded topic whose messages wait for an answer before later ones play (empty: no pacing)");
    s.field("pace_response_topic", &ReplayConfig::pace_response_topic,
            "topic of the answers (a topic of the contract; matched by header stamp)")
        .check([](const std::string& t) { return find_topic(t) ? std::string() : "not a topic of the contract"; },
               "a topic of the contract");
    s.field("pace_hold_s", &ReplayConfig::pace_hold_s,
            "recording time after a paced message from which messages wait for its answer, s").range(0.0, 10.0);
    s.field("pace_timeout_s", &ReplayConfig::pace_timeout_s, "longest wait for one answer, s").range(0.01, 3600.0);
  }
};

int replay(Node& node, const ReplayConfig& cfg, const std::vector<std::string>& files) {
  ReplaySelection sel;
  sel.topics = cfg.topics;
  for (const auto& r : cfg.remap) sel.remap.insert(parse_remap(r));
  sel.start_offset_s = cfg.start_offset_s;
  sel.duration_s = cfg.duration_s;
  sel.force_reliable = cfg.qos == "reliable";
  ReplaySource source(files, sel);
  if (source.topics().empty()) throw std::runtime_error("the recording has no topic to play");

  std::vector<std::shared_ptr<Publisher<RawSample>>> writers;
  size_t pace_index = SIZE_MAX;
  for (const auto& t : source.topics()) {
    if (!cfg.pace_topic.empty() && t.recorded_topic == cfg.pace_topic) pace_index = writers.size();
    writers.push_back(node.advertise_raw(t.topic, t.dds_type, t.qos));
    LOG_INFO << "playing " << t.recorded_topic << (t.topic != t.recorded_topic ? " as " + t.topic : "") << " ["
             << t.dds_type << ", " << (t.qos.reliable ? "reliable" : "best-effort")
             << (t.qos.transient_local ? ", transient-local" : "") << "]";
  }
  // Answers to paced messages, by header stamp.
  std::mutex answers_mutex;
  std::condition_variable answers_cv;
  std::set<int64_t> answers;
  std::shared_ptr<Subscription<RawSample>> answer_reader;
  Counter& pace_timeouts = node.counter("pace timeouts");
  if (!cfg.pace_topic.empty()) {
    if (pace_index == SIZE_MAX) throw config::ConfigError("<config>", 0, "pace_topic", "'" + cfg.pace_topic + "' is not in the recording");
    const TopicSpec* spec = find_topic(cfg.pace_response_topic);
    answer_reader = node.subscribe_raw(cfg.pace_response_topic, spec->type, qos_spec(spec->qos),
                                       [&](const RawSample& s, const ReceiveInfo&) {
                                         const std::optional<int64_t> stamp = header_stamp_of(s.data);
                                         if (!stamp) return;
                                         std::lock_guard<std::mutex> lock(answers_mutex);
                                         answers.insert(*stamp);
                                         answers_cv.notify_all();
                                       });
    LOG_INFO << "pacing: " << cfg.pace_topic << " waits for " << cfg.pace_response_topic << " (hold " << cfg.pace_hold_s << " s)";
  }
  if (cfg.wait_for_subscribers) {
    for (size_t i = 0; i < writers.size(); ++i) {
      if (!writers[i]->wait_for_subscribers(1, std::chrono::milliseconds(static_cast<int64_t>(cfg.wait_timeout_s * 1000)))) {
        throw std::runtime_error("no subscriber for " + writers[i]->topic() + " after " +
                                 std::to_string(cfg.wait_timeout_s) + " s");
      }
    }
  }

  // A writer counts a reader as matched as soon as it has discovered it; the reader may need a
  // moment more to match the writer. Starting at once would deliver the first samples in a burst.
  double delay = cfg.start_delay_s;
  if (cfg.wait_for_subscribers) delay = std::max(delay, 0.5);
  if (delay > 0) std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int64_t>(delay * 1000)));

  std::atomic<bool> stop{false};
  std::atomic<uint64_t> published{0};
  std::atomic<uint64_t> position_ns{0};
  std::string failure;
  // Reading (decompressing chunks) runs ahead on its own thread, so a chunk boundary never
  // delays a message: the player only waits for each message's due time and publishes it.
  struct Item {
    size_t topic;
    uint64_t log_time;
    std::vector<uint8_t> data;
  };
  std::mutex queue_mutex;
  std::condition_variable queue_cv;
  std::deque<Item> queue;
  uint64_t queued_bytes = 0;
  bool reading_done = false;
  constexpr uint64_t kReadAhead = 256ULL * 1024 * 1024;
  std::thread reader([&] {
    // Reading ahead is background work: it must not take the core from the player at a due time.
    ::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 10);
    try {
      do {
        source.for_each([&](size_t topic, const mcap::Message& m) {
          // The copy happens outside the lock: the player must never wait for it.
          Item item{topic, m.log_time, m.data};
          std::unique_lock<std::mutex> lock(queue_mutex);
          queue_cv.wait(lock, [&] { return stop || queued_bytes < kReadAhead; });
          if (stop) return false;
          queued_bytes += item.data.size();
          queue.push_back(std::move(item));
          queue_cv.notify_all();
          return true;
        });
        // A loop marker: the player restarts its clock at each pass.
        std::lock_guard<std::mutex> lock(queue_mutex);
        queue.push_back({SIZE_MAX, 0, {}});
        queue_cv.notify_all();
      } while (cfg.loop && !stop);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(queue_mutex);
      failure = e.what();
    }
    std::lock_guard<std::mutex> lock(queue_mutex);
    reading_done = true;
    queue_cv.notify_all();
  });
  std::thread player([&] {
    RawSample sample;
    bool new_pass = true;
    struct Awaited {
      uint64_t log_time;
      int64_t stamp;
    };
    std::deque<Awaited> awaited;  // paced messages without an answer yet, oldest first
    const uint64_t hold_ns = static_cast<uint64_t>(std::llround(cfg.pace_hold_s * 1e9));
    auto wall_start = std::chrono::steady_clock::now();
    const uint64_t t0 = source.start_time();
    for (;;) {
      Item item;
      {
        std::unique_lock<std::mutex> lock(queue_mutex);
        const auto wait_start = std::chrono::steady_clock::now();
        queue_cv.wait(lock, [&] { return stop || !queue.empty() || reading_done; });
        const double wait_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wait_start).count();
        if (wait_ms > 5.0) {
          LOG_DEBUG << "waited " << wait_ms << " ms for the reader";
        }
        if (stop || queue.empty()) break;
        item = std::move(queue.front());
        queue.pop_front();
        queued_bytes -= item.data.size();
        queue_cv.notify_all();
      }
      if (item.topic == SIZE_MAX) {
        new_pass = true;
        continue;
      }
      if (new_pass) {
        // Pre-roll: let the reader get a second ahead (or to the end) before the clock starts.
        std::unique_lock<std::mutex> lock(queue_mutex);
        queue_cv.wait(lock, [&] {
          return stop || reading_done || queued_bytes >= kReadAhead / 2 ||
                 (!queue.empty() && queue.back().log_time >= item.log_time + 1000000000ULL);
        });
        wall_start = std::chrono::steady_clock::now() -
                     std::chrono::nanoseconds(static_cast<int64_t>((item.log_time - t0) / std::max(cfg.rate, 1e-9)));
        if (cfg.rate == 0) wall_start = std::chrono::steady_clock::now();
        new_pass = false;
      }
      // Pacing: the oldest unanswered paced message holds back everything from its hold time on.
      while (!stop && !awaited.empty() && item.log_time >= awaited.front().log_time + hold_ns) {
        const auto wait_start = std::chrono::steady_clock::now();
        std::unique_lock<std::mutex> lock(answers_mutex);
        const bool answered = answers_cv.wait_for(lock, std::chrono::duration<double>(cfg.pace_timeout_s), [&] {
          return stop || answers.count(awaited.front().stamp) > 0;
        });
        answers.erase(answers.begin(), answers.upper_bound(awaited.front().stamp));
        lock.unlock();
        if (!answered) {
          pace_timeouts++;
          LOG_WARN << "no answer on " << cfg.pace_response_topic << " for stamp " << awaited.front().stamp << " after "
                   << cfg.pace_timeout_s << " s; playing on";
        }
        awaited.pop_front();
        // The answer's readers (the next stage) get it over their own path; a moment for it to land.
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        wall_start += std::chrono::steady_clock::now() - wait_start;  // the recording's clock stood still
      }
      if (stop) break;
      if (cfg.rate > 0) {
        const auto due = wall_start + std::chrono::nanoseconds(static_cast<int64_t>((item.log_time - t0) / cfg.rate));
        // Sleep in slices so a stop request is honoured quickly.
        while (!stop && std::chrono::steady_clock::now() < due) {
          std::this_thread::sleep_until(std::min(due, std::chrono::steady_clock::now() + std::chrono::milliseconds(50)));
        }
        if (stop) break;
      }
      sample.data = std::move(item.data);
      auto& w = *writers[item.topic];
      const auto write_start = std::chrono::steady_clock::now();
      w.publish(sample);
      const double write_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - write_start).count();
      if (write_ms > 5.0) {
        LOG_DEBUG << "writing " << w.topic() << " took " << write_ms << " ms";
      }
      if (cfg.rate == 0 &&
          w.writer()->get_qos().reliability().kind == eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS) {
        w.writer()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
      }
      published++;
      position_ns = item.log_time - t0;
      if (item.topic == pace_index) {
        if (const std::optional<int64_t> stamp = header_stamp_of(sample.data)) awaited.push_back({item.log_time, *stamp});
      }
    }
    // Let reliable readers receive the end of the recording before the writers go away.
    if (!stop) {
      for (auto& w : writers) w->writer()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    }
    node.stop();
  });
  const double total_s = (source.end_time() - source.start_time()) * 1e-9;
  node.every(cfg.progress_period_s, [&] {
    LOG_INFO << "replayed " << published.load() << " messages, " << std::fixed << std::setprecision(1)
             << position_ns.load() * 1e-9 << " / " << total_s << " s";
  });
  node.spin();
  {
    std::lock_guard<std::mutex> lock(queue_mutex);
    stop = true;
    queue_cv.notify_all();
  }
  player.join();
  reader.join();
  if (!failure.empty()) throw std::runtime_error(failure);
  LOG_INFO << "replayed " << published.load() << " messages";
  return 0;
}

}  // namespace
}  // namespace milepost::record

int main(int argc, char** argv) {
  using namespace milepost;
  using namespace milepost::record;
  // Shortcuts for the usual keys; each becomes --set KEY=VALUE and is validated like the file.
  const std::vector<std::pair<std::string, std::string>> aliases = {
      {"rate", "rate"}, {"start-offset", "start_offset_s"}, {"duration", "duration_s"},
      {"topics", "topics"}, {"remap", "remap"}, {"qos", "qos"}};
  std::vector<std::string> args(argv, argv + argc);
  std::vector<std::string> rewritten{args[0]};
  for (size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    bool done = false;
    for (const auto& [flag, key] : aliases) {
      if (a == "--" + flag && i + 1 < args.size()) {
        std::string v = args[++i];
        if (key == "rate" && v == "max") v = "0";
        if (key == "topics" || key == "remap") v = "[" + v + "]";
        rewritten.push_back("--set");
        rewritten.push_back(key + "=" + v);
        done = true;
        break;
      }
    }
    if (done) continue;
    if (a == "--loop" || a == "--wait-for-subscribers") {
      rewritten.push_back("--set");
      rewritten.push_back(std::string(a == "--loop" ? "loop" : "wait_for_subscribers") + "=true");
      continue;
    }
    rewritten.push_back(a);
  }
  std::vector<char*> argv2;
  for (auto& a : rewritten) argv2.push_back(a.data());
  NodeMainSpec spec;
  spec.program = "milepost-replay";
  spec.component = "replayer";
  spec.summary =
      "Publishes recorded MCAP topics with their recorded timing, types and QoS.\n"
      "Shortcuts: --rate R|max, --start-offset S, --duration S, --topics a,b, --remap /a:=/b,\n"
      "--loop, --wait-for-subscribers, --qos recorded|reliable (each the same as --set KEY=VALUE).\n"
      "Exits 0 at the end of the recording.";
  spec.extra_options = [](cli::ArgParser& a) { a.positional("FILE", "MCAP recordings", true, true); };
  return run_node<ReplayConfig>(static_cast<int>(argv2.size()), argv2.data(), spec,
                                [](Node& node, const ReplayConfig& cfg, const cli::ArgParser& a) {
                                  return replay(node, cfg, a.positionals());
                                });
}
