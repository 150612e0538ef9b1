// milepost-topic: what `ros2 topic` does, for the milepost DDS graph, with no per-type code:
// types come from discovery, payloads are decoded with the IDL compiled into the tool.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "milepost/common/cdr_value.hpp"
#include "milepost/common/cli.hpp"
#include "milepost/common/discovery.hpp"
#include "milepost/common/domain.hpp"
#include "milepost/common/idl_reflection.hpp"
#include "milepost/common/log.hpp"
#include "milepost/common/node.hpp"
#include "milepost/common/shutdown.hpp"
#include "milepost/common/topics.hpp"

namespace milepost {
namespace {

const char* kSummary =
    "Inspect the milepost DDS graph.\n\n"
    "commands:\n"
    "  list                 topics with their types, writers and readers (discovery)\n"
    "  echo TOPIC           print each message field by field\n"
    "  hz TOPIC...          message rate per topic\n"
    "  bw TOPIC...          bandwidth per topic\n"
    "  contract             the system's topic contract (name, type, rate, QoS)";

struct Tool {
  GraphObserver observer;
  std::unique_ptr<Node> node;

  explicit Tool(const cli::ArgParser& args) {
    NodeOptions options;
    options.heartbeat = false;
    options.listener = &observer;
    if (auto d = args.get_optional("domain")) options.domain_id = static_cast<int>(cli::parse_int(*d, "--domain"));
    node = std::make_unique<Node>("milepost_topic", options);
    observer.set_self(node->participant().get()->guid().guidPrefix);
    if (args.has("duration")) {
      node->every(args.get_double("duration"), [this] { node->stop(); });
    }
  }
};

// Subscribes (raw) to each topic as soon as a writer for it is discovered.
void subscribe_when_discovered(
    Tool& tool, const std::vector<std::string>& topics,
    std::function<void(const std::string& topic, const std::string& type, const RawSample&,
                       const ReceiveInfo&)> on_sample) {
  auto pending = std::make_shared<std::set<std::string>>(topics.begin(), topics.end());
  auto attach = [&tool, pending, on_sample] {
    for (auto it = pending->begin(); it != pending->end();) {
      auto type = tool.observer.writer_type(*it);
      if (!type) {
        ++it;
        continue;
      }
      const std::string topic = *it, type_name = *type;
      tool.node->subscribe_raw(
          topic, type_name, QosSpec{false, false, 100},
          [topic, type_name, on_sample](const RawSample& s, const ReceiveInfo& ri) {
            on_sample(topic, type_name, s, ri);
          },
          1000);
      LOG_DEBUG << "subscribed to " << topic << " (" << type_name << ")";
      it = pending->erase(it);
    }
  };
  attach();
  tool.node->every(0.1, attach);
}

int cmd_list(const cli::ArgParser& args) {
  Tool tool(args);
  const double wait_s = args.has("duration") ? args.get_double("duration") : 2.0;
  tool.node->executor().run_until([] { return false; }, std::chrono::milliseconds(static_cast<int64_t>(wait_s * 1000)));
  struct Row {
    std::string type;
    int writers = 0, readers = 0;
    std::set<std::string> qos;
  };
  std::map<std::string, Row> rows;
  for (const auto& e : tool.observer.endpoints()) {
    auto& r = rows[e.topic];
    r.type = e.type;
    (e.is_writer ? r.writers : r.readers)++;
    if (e.is_writer) r.qos.insert(std::string(e.reliable ? "reliable" : "best-effort") + (e.transient_local ? "+transient-local" : ""));
  }
  const bool verbose = args.has("verbose");
  for (const auto& [topic, r] : rows) {
    std::cout << topic;
    if (verbose || args.has("show-types")) std::cout << " [" << r.type << "]";
    if (verbose) {
      std::cout << "  writers " << r.writers << ", readers " << r.readers;
      for (const auto& q : r.qos) std::cout << ", " << q;
    }
    std::cout << "\n";
  }
  if (rows.empty()) std::cerr << "no topics discovered on domain " << tool.node->domain_id() << "\n";
  return 0;
}

int cmd_echo(const cli::ArgParser& args) {
  const auto& pos = args.positionals();
  if (pos.size() != 2) throw cli::UsageError("echo takes one TOPIC");
  Tool tool(args);
  const long long count = args.has("count") ? args.get_int("count") : (args.has("once") ? 1 : 0);
  const bool json = args.has("json");
  cdr::PrintOptions print;
  print.max_array = args.has("full") ? 0 : static_cast<size_t>(args.get_int("max-array"));
  long long printed = 0;
  subscribe_when_discovered(tool, {pos[1]}, [&](const std::string&, const std::string& type,
                                                const RawSample& s, const ReceiveInfo&) {
    if (count > 0 && printed >= count) return;
    try {
      const cdr::Value v = cdr::decode(type, s.data.data(), s.data.size());
      std::cout << (json ? cdr::to_json(v) + "\n" : cdr::to_yaml(v, print) + "---\n");
    } catch (const std::exception& e) {
      std::cout << "(" << s.data.size() << " bytes of " << type << ": " << e.what() << ")\n---\n";
    }
    std::cout.flush();
    if (count > 0 && ++printed >= count) tool.node->stop();
  });
  tool.node->spin();
  return 0;
}

struct RateWindow {
  std::deque<int64_t> stamps;  // reception times, ns
  std::deque<size_t> sizes;
  uint64_t total = 0;
  uint64_t bytes = 0;
};

int cmd_rate(const cli::ArgParser& args, bool bandwidth) {
  std::vector<std::string> topics(args.positionals().begin() + 1, args.positionals().end());
  if (topics.empty()) throw cli::UsageError(std::string(bandwidth ? "bw" : "hz") + " needs at least one TOPIC");
  const size_t window = static_cast<size_t>(args.get_int("window"));
  const double min_rate = args.has("min-rate") ? args.get_double("min-rate") : 0.0;
  Tool tool(args);
  std::map<std::string, RateWindow> windows;
  for (const auto& t : topics) windows[t];
  subscribe_when_discovered(tool, topics, [&](const std::string& topic, const std::string&,
                                              const RawSample& s, const ReceiveInfo& ri) {
    auto& w = windows[topic];
    w.stamps.push_back(ri.reception_timestamp_ns);
    w.sizes.push_back(s.data.size());
    while (w.stamps.size() > window) {
      w.stamps.pop_front();
      w.sizes.pop_front();
    }
    w.total++;
    w.bytes += s.data.size();
  });
  auto rate_of = [](const RateWindow& w) {
    if (w.stamps.size() < 2) return 0.0;
    return (w.stamps.size() - 1) / ((w.stamps.back() - w.stamps.front()) * 1e-9);
  };
  auto report = [&] {
    for (const auto& [topic, w] : windows) {
      std::ostringstream o;
      o << std::fixed;
      if (w.stamps.size() < 2) {
        o << topic << ": no messages yet";
      } else if (!bandwidth) {
        std::vector<double> dt;
        for (size_t i = 1; i < w.stamps.size(); ++i) dt.push_back((w.stamps[i] - w.stamps[i - 1]) * 1e-9);
        double mean = 0, var = 0;
        for (double d : dt) mean += d;
        mean /= dt.size();
        for (double d : dt) var += (d - mean) * (d - mean);
        o << topic << ": average rate " << std::setprecision(3) << 1.0 / mean << " Hz"
          << std::setprecision(4) << "  min " << *std::min_element(dt.begin(), dt.end()) << " s  max "
          << *std::max_element(dt.begin(), dt.end()) << " s  std dev " << std::sqrt(var / dt.size())
          << " s  window " << w.stamps.size();
      } else {
        double sum = 0;
        for (size_t i = 1; i < w.sizes.size(); ++i) sum += w.sizes[i];
        const double span = (w.stamps.back() - w.stamps.front()) * 1e-9;
        const double mean_size = sum / (w.sizes.size() - 1);
        o << topic << ": " << std::setprecision(2) << sum / span / 1e6 << " MB/s  mean "
          << std::setprecision(1) << mean_size / 1e3 << " kB  min "
          << *std::min_element(w.sizes.begin(), w.sizes.end()) / 1e3 << " kB  max "
          << *std::max_element(w.sizes.begin(), w.sizes.end()) / 1e3 << " kB  window " << w.sizes.size();
      }
      std::cout << o.str() << "\n";
    }
    std::cout.flush();
  };
  tool.node->every(args.get_double("period"), report);
  tool.node->spin();
  if (args.has("duration")) report();  // the final figures, whatever the period
  int rc = 0;
  if (min_rate > 0) {
    for (const auto& [topic, w] : windows) {
      const double r = rate_of(w);
      if (r < min_rate) {
        std::cerr << topic << ": rate " << r << " Hz is below --min-rate " << min_rate << "\n";
        rc = 1;
      }
    }
  }
  return rc;
}

int cmd_contract() {
  std::cout << contract_markdown();
  return 0;
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  using namespace milepost;
  return cli::run_main("milepost-topic", [&]() -> int {
    cli::ArgParser args("milepost-topic", kSummary);
    args.positional("COMMAND", "list | echo | hz | bw | contract")
        .positional("TOPIC", "topic name(s)", false, true)
        .option("domain", "N", "DDS domain id (default: MILEPOST_DOMAIN_ID, ROS_DOMAIN_ID, 0)")
        .option("duration", "S", "stop after S seconds (list: discovery time, default 2)")
        .flag("verbose", "list: writers, readers and QoS per topic")
        .flag("show-types", "list: show each topic's type")
        .flag("once", "echo: print one message and exit")
        .option("count", "N", "echo: print N messages and exit")
        .flag("full", "echo: print every element of long sequences")
        .option("max-array", "N", "echo: elements shown per sequence", "16")
        .flag("json", "echo: one JSON object per line")
        .option("window", "N", "hz/bw: samples in the sliding window", "100")
        .option("period", "S", "hz/bw: report period, s", "1.0")
        .option("min-rate", "HZ", "hz: exit 1 if a topic's final rate is below HZ (with --duration)")
        .option("log-level", "LEVEL", "debug, info, warn, error or off", "warn");
    if (!args.parse(argc, argv)) return 0;
    log::Level level;
    if (!log::parse_level(args.get("log-level"), level)) throw cli::UsageError("bad --log-level");
    log::set_level(level);
    const std::string cmd = args.positionals()[0];
    if (cmd == "contract") return cmd_contract();
    shutdown::install();
    if (cmd == "list") return cmd_list(args);
    if (cmd == "echo") return cmd_echo(args);
    if (cmd == "hz") return cmd_rate(args, false);
    if (cmd == "bw") return cmd_rate(args, true);
    throw cli::UsageError("unknown command '" + cmd + "' (list, echo, hz, bw, contract)");
  });
}
