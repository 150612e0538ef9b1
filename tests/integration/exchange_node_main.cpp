// milepost-test-exchange: one side of the multi-process exchange test. The publisher sends
// `--messages` samples of every contract type (and a large point cloud); the subscriber rebuilds
// each expected sample from its seq and compares it field by field; both exit 0 on success.
#include <iostream>
#include <map>

#include "milepost/common/cli.hpp"
#include "milepost/common/log.hpp"
#include "milepost/common/node.hpp"
#include "milepost/common/shutdown.hpp"
#include "sample_messages.hpp"

namespace milepost {
namespace {

struct Options {
  int messages = 5;
  size_t cloud_points = 100000;
  double timeout_s = 60.0;
};

template <typename T>
std::string topic_of() {
  std::string name = msg::TypeSupport<T>::name;
  return "/test/" + name.substr(name.rfind(':') + 1);
}

class PublisherSide {
 public:
  PublisherSide(Node& node, const Options& o) : node_(node), o_(o) {}
  template <typename T>
  bool run_type() {
    auto pub = node_.advertise<T>(topic_of<T>(), QosPreset::State);
    if (!pub->wait_for_subscribers(1, std::chrono::milliseconds(static_cast<int>(o_.timeout_s * 1000)))) {
      std::cerr << "no subscriber for " << topic_of<T>() << "\n";
      return false;
    }
    for (int i = 0; i < o_.messages; ++i) {
      if (!pub->publish(testing::sample_of<T>(static_cast<uint64_t>(i), o_.cloud_points))) {
        std::cerr << "write failed on " << topic_of<T>() << "\n";
        return false;
      }
    }
    pubs_.push_back([pub] {
      return pub->writer()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(30, 0)) ==
             eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
    });
    return true;
  }
  bool wait_acked() {
    bool ok = true;
    for (auto& f : pubs_) ok = f() && ok;
    return ok;
  }

 private:
  Node& node_;
  Options o_;
  std::vector<std::function<bool()>> pubs_;
};

class SubscriberSide {
 public:
  SubscriberSide(Node& node, const Options& o) : node_(node), o_(o) {}
  template <typename T>
  void subscribe() {
    const std::string topic = topic_of<T>();
    auto& st = status_[topic];
    node_.subscribe<T>(topic, QosPreset::State, [this, topic, &st](const T& m) {
      const uint64_t seq = m.header().seq();
      if (m == testing::sample_of<T>(seq, o_.cloud_points)) {
        st.good++;
      } else {
        st.bad++;
        std::cerr << topic << ": sample " << seq << " differs from what was sent\n";
      }
    }, 100);
  }
  bool done() const {
    for (const auto& [t, s] : status_) {
      if (s.good + s.bad < o_.messages) return false;
    }
    return true;
  }
  bool all_good() const {
    bool ok = true;
    for (const auto& [t, s] : status_) {
      std::cout << t << ": " << s.good << " equal, " << s.bad << " different, of " << o_.messages << "\n";
      ok = ok && s.good == o_.messages && s.bad == 0;
    }
    return ok;
  }

 private:
  struct Status {
    int good = 0, bad = 0;
  };
  Node& node_;
  Options o_;
  std::map<std::string, Status> status_;
};

template <typename Side>
void for_each_type(Side& side) {
  side.template subscribe<msg::PointCloud>();
  side.template subscribe<msg::Imu>();
  side.template subscribe<msg::GnssFix>();
  side.template subscribe<msg::VehicleCommand>();
  side.template subscribe<msg::LidarPose>();
  side.template subscribe<msg::Pva>();
  side.template subscribe<msg::LocalizationOutput>();
  side.template subscribe<msg::GroundTruth>();
  side.template subscribe<msg::Diagnostics>();
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  using namespace milepost;
  return cli::run_main("milepost-test-exchange", [&]() -> int {
    cli::ArgParser args("milepost-test-exchange",
                        "One side of the multi-process exchange test of every topic type.");
    args.option("role", "ROLE", "publisher or subscriber")
        .option("messages", "N", "samples per type", "5")
        .option("cloud-points", "N", "points in each point cloud (100000 = 2.2 MB)", "100000")
        .option("timeout", "S", "give up after S seconds", "60");
    if (!args.parse(argc, argv)) return 0;
    Options o;
    o.messages = static_cast<int>(args.get_int("messages"));
    o.cloud_points = static_cast<size_t>(args.get_int("cloud-points"));
    o.timeout_s = args.get_double("timeout");
    const std::string role = args.get("role");
    log::set_component(role);
    shutdown::install();
    Node node("exchange_" + role);
    if (role == "subscriber") {
      SubscriberSide side(node, o);
      for_each_type(side);
      node.executor().run_until([&] { return side.done(); },
                                std::chrono::milliseconds(static_cast<int64_t>(o.timeout_s * 1000)));
      return side.all_good() ? 0 : 1;
    }
    if (role == "publisher") {
      PublisherSide side(node, o);
      bool ok = side.run_type<msg::PointCloud>() && side.run_type<msg::Imu>() &&
                side.run_type<msg::GnssFix>() && side.run_type<msg::VehicleCommand>() &&
                side.run_type<msg::LidarPose>() && side.run_type<msg::Pva>() &&
                side.run_type<msg::LocalizationOutput>() && side.run_type<msg::GroundTruth>() &&
                side.run_type<msg::Diagnostics>();
      ok = side.wait_acked() && ok;
      std::cout << (ok ? "published and acknowledged\n" : "publishing failed\n");
      return ok ? 0 : 1;
    }
    throw cli::UsageError("--role must be publisher or subscriber");
  });
}
