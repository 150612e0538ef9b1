// milepost-record: records chosen topics (or every topic it discovers) to MCAP, with no per-type
// code: each topic's type name comes from discovery and its payload is kept as it arrived.
#include <iomanip>
#include <set>
#include <sstream>

#include "milepost/common/discovery.hpp"
#include "milepost/common/node_main.hpp"
#include "milepost/record/recording.hpp"

namespace milepost::record {
namespace {

struct RecorderConfig {
  std::string output = "recording.mcap";
  std::vector<std::string> topics;   // empty: every topic discovered
  std::vector<std::string> exclude;
  std::string compression = "zstd";
  double chunk_size_mb = 4.0;
  double split_size_mb = 0.0;
  double split_duration_s = 0.0;
  double flush_period_s = 1.0;
  double duration_s = 0.0;
  double queue_mb = 1024.0;
  double status_period_s = 5.0;

  static void describe(config::Schema<RecorderConfig>& s) {
    s.field("output", &RecorderConfig::output, "MCAP file (with splitting: NAME_0000.mcap, ...)")
        .check([](const std::string& v) { return v.empty() ? "must not be empty" : ""; }, "a file name");
    s.field("topics", &RecorderConfig::topics, "topics to record; empty: every topic discovered");
    s.field("exclude", &RecorderConfig::exclude, "topics never recorded");
    s.field("compression", &RecorderConfig::compression, "chunk compression").one_of({"zstd", "lz4", "none"});
    s.field("chunk_size_mb", &RecorderConfig::chunk_size_mb, "uncompressed MB per chunk").range(0.01, 1024.0);
    s.field("split_size_mb", &RecorderConfig::split_size_mb, "start a new file after this many MB (0: never)").range(0.0, 1e7);
    s.field("split_duration_s", &RecorderConfig::split_duration_s, "start a new file after this long (0: never)").range(0.0, 1e7);
    s.field("flush_period_s", &RecorderConfig::flush_period_s, "close and flush a chunk at least this often").range(0.05, 3600.0);
    s.field("duration_s", &RecorderConfig::duration_s, "stop after this long (0: when stopped)").range(0.0, 1e7);
    s.field("queue_mb", &RecorderConfig::queue_mb, "MB waiting for the disk before samples are dropped").range(1.0, 65536.0);
    s.field("status_period_s", &RecorderConfig::status_period_s, "progress line period").range(0.1, 3600.0);
  }
};

mcap::Compression compression_of(const std::string& name) {
  if (name == "lz4") return mcap::Compression::Lz4;
  if (name == "none") return mcap::Compression::None;
  return mcap::Compression::Zstd;
}

int run_recorder(Node& node, const RecorderConfig& cfg, GraphObserver& observer) {
  RecordingOptions o;
  o.output = cfg.output;
  o.compression = compression_of(cfg.compression);
  o.chunk_size = static_cast<uint64_t>(cfg.chunk_size_mb * 1024 * 1024);
  o.split_size_bytes = static_cast<uint64_t>(cfg.split_size_mb * 1024 * 1024);
  o.split_duration_ns = static_cast<uint64_t>(cfg.split_duration_s * 1e9);
  o.flush_period_ns = static_cast<uint64_t>(cfg.flush_period_s * 1e9);
  o.queue_limit_bytes = static_cast<uint64_t>(cfg.queue_mb * 1024 * 1024);
  RecordingWriter writer(o);

  const std::set<std::string> wanted(cfg.topics.begin(), cfg.topics.end());
  const std::set<std::string> excluded(cfg.exclude.begin(), cfg.exclude.end());
  std::set<std::string> subscribed;
  Counter& dropped_by_dds = node.counter("dropped (node behind)");
  Counter& dropped_by_queue = node.counter("dropped (disk behind)");
  Counter& recorded = node.counter("messages recorded");
  std::vector<std::shared_ptr<Subscription<RawSample>>> subs;

  auto attach = [&] {
    for (const auto& e : observer.endpoints()) {
      if (!e.is_writer || subscribed.count(e.topic) || excluded.count(e.topic)) continue;
      if (!wanted.empty() && !wanted.count(e.topic)) continue;
      // Match what the writer offers: a reliable reader for a reliable writer (no loss), a
      // transient-local one for latched data.
      const QosSpec qos{e.reliable, e.transient_local, 100};
      const std::string topic = e.topic, type = e.type;
      subs.push_back(node.subscribe_raw(
          topic, type, qos,
          [&, topic, type, qos](const RawSample& s, const ReceiveInfo& ri) {
            IncomingSample in;
            in.topic = topic;
            in.type = type;
            in.qos = qos;
            in.log_time = static_cast<uint64_t>(ri.reception_timestamp_ns);
            in.publish_time = static_cast<uint64_t>(ri.source_timestamp_ns);
            in.data = s.data;
            if (writer.push(std::move(in))) {
              recorded++;
            } else {
              dropped_by_queue++;
            }
          },
          10000));
      subscribed.insert(topic);
      LOG_INFO << "recording " << topic << " [" << type << "]";
    }
    uint64_t d = 0;
    for (const auto& s : subs) d += s->dropped();
    dropped_by_dds = static_cast<int64_t>(d);
    if (!writer.error().empty()) node.stop();
  };
  attach();
  node.every(0.1, attach);
  node.every(cfg.status_period_s, [&] {
    LOG_INFO << "recorded " << recorded.load() << " messages on " << subscribed.size() << " topics, "
             << std::fixed << std::setprecision(1) << writer.bytes_written() / 1e6 << " MB written, "
             << dropped_by_dds.load() + dropped_by_queue.load() << " dropped";
  });
  if (cfg.duration_s > 0) node.every(cfg.duration_s, [&] { node.stop(); });
  node.spin();
  // Stop the subscriptions before closing the file, so nothing arrives after the summary.
  subs.clear();
  writer.close();
  for (const auto& [topic, st] : writer.stats()) {
    LOG_INFO << topic << ": " << st.messages << " messages, " << std::fixed << std::setprecision(2)
             << st.bytes / 1e6 << " MB";
  }
  std::string files;
  for (const auto& f : writer.files()) files += (files.empty() ? "" : ", ") + f;
  LOG_INFO << "closed " << (files.empty() ? std::string("no file (nothing received)") : files)
           << "; dropped " << writer.dropped() + static_cast<uint64_t>(dropped_by_dds.load());
  if (!writer.error().empty()) {
    LOG_ERROR << writer.error();
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace milepost::record

int main(int argc, char** argv) {
  using namespace milepost;
  using namespace milepost::record;
  NodeMainSpec spec;
  spec.program = "milepost-record";
  spec.component = "recorder";
  spec.summary =
      "Records DDS topics to MCAP (omgidl schemas for milepost types, cdr messages).\n"
      "TOPIC arguments (or the topics key) choose what to record; none: every topic discovered.\n"
      "SIGINT/SIGTERM close a complete, indexed file.";
  spec.extra_options = [](cli::ArgParser& a) {
    a.option("output", "FILE", "the MCAP file (same as --set output=FILE)");
    a.positional("TOPIC", "topics to record", false, true);
  };
  static GraphObserver observer;
  spec.listener = &observer;
  return run_node<RecorderConfig>(
      argc, argv, spec, [](Node& node, const RecorderConfig& loaded, const cli::ArgParser& args) {
        RecorderConfig cfg = loaded;
        if (auto o = args.get_optional("output")) cfg.output = *o;
        if (!args.positionals().empty()) cfg.topics = args.positionals();
        observer.set_self(node.participant().get()->guid().guidPrefix);
        return run_recorder(node, cfg, observer);
      });
}
