// milepost-demo-node: exercises the DDS graph before the real components exist in a process slot.
// It publishes the configured topics of the contract at their nominal rates with the motion of a
// truck driving east at constant speed on a UTM coordinate, subscribes to the configured topics,
// and reports what it received (log and /diagnostics counters).
#include <cmath>
#include <map>
#include <memory>
#include <random>

#include "milepost/common/node_main.hpp"
#include "milepost/common/topics.hpp"

namespace milepost {
namespace {

struct DemoNodeConfig {
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
  double speed_mps = 25.0;
  double start_easting = 620000.0;
  double start_northing = 3460000.0;
  int cloud_points = 30000;
  double rate_scale = 1.0;
  double report_period_s = 5.0;
  // Stop by itself after this long (wall clock); 0 = run until stopped.
  double duration_s = 0.0;

  static std::string check_topics(const std::vector<std::string>& names) {
    for (const auto& n : names) {
      if (find_topic(n) == nullptr) return "'" + n + "' is not a topic of the contract (see milepost-topic contract)";
    }
    return {};
  }
  static void describe(config::Schema<DemoNodeConfig>& s) {
    s.field("publish", &DemoNodeConfig::publish, "topics to publish").check(check_topics, "topics of the contract");
    s.field("subscribe", &DemoNodeConfig::subscribe, "topics to subscribe to").check(check_topics, "topics of the contract");
    s.field("speed_mps", &DemoNodeConfig::speed_mps, "truck speed, m/s").range(0.0, 50.0);
    s.field("start_easting", &DemoNodeConfig::start_easting, "UTM easting at t=0, m").range(166000.0, 834000.0);
    s.field("start_northing", &DemoNodeConfig::start_northing, "UTM northing at t=0, m").range(0.0, 10000000.0);
    s.field("cloud_points", &DemoNodeConfig::cloud_points, "points per cloud").range(1, 300000);
    s.field("rate_scale", &DemoNodeConfig::rate_scale, "multiplies every nominal rate").range(0.01, 10.0);
    s.field("report_period_s", &DemoNodeConfig::report_period_s, "receive report period, s").range(0.1, 3600.0);
    s.field("duration_s", &DemoNodeConfig::duration_s, "stop after this long, s (0 = never)").range(0.0, 1e6);
  }
};

// The truck's motion at sensor time t.
struct Motion {
  double x, y, z, yaw, speed;
};

class DemoTraffic {
 public:
  DemoTraffic(Node& node, const DemoNodeConfig& cfg) : node_(node), cfg_(cfg), t0_(wall_ns()) {
    for (const auto& name : cfg.publish) start_publishing(*find_topic(name));
    for (const auto& name : cfg.subscribe) start_subscribing(*find_topic(name));
    node.every(cfg.report_period_s, [this] { report(); });
  }

 private:
  static TimeNs wall_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  }
  Motion motion(TimeNs t) const {
    const double s = to_seconds(t - t0_);
    return {cfg_.start_easting + cfg_.speed_mps * s, cfg_.start_northing, 180.0, 0.0, cfg_.speed_mps};
  }
  template <typename Header>
  void stamp(Header& h, TimeNs t, const std::string& frame, uint64_t seq) {
    h.stamp(to_msg_time(t));
    h.frame_id(frame);
    h.seq(seq);
  }
  static msg::Pose pose_of(const Motion& m) {
    msg::Pose p;
    p.position().x(m.x);
    p.position().y(m.y);
    p.position().z(m.z);
    p.orientation().z(std::sin(m.yaw / 2));
    p.orientation().w(std::cos(m.yaw / 2));
    return p;
  }

  template <typename T, typename Fill>
  void periodic(const TopicSpec& spec, Fill fill) {
    auto pub = node_.advertise<T>(spec.name, spec.qos);
    auto seq = std::make_shared<uint64_t>(0);
    Counter& sent = node_.counter(spec.name + " sent");
    node_.every(1.0 / (spec.rate_hz * cfg_.rate_scale), [this, pub, seq, fill, &sent] {
      T m;
      fill(m, wall_ns(), (*seq)++);
      if (pub->publish(m)) sent++;
    });
  }

  void start_publishing(const TopicSpec& spec) {
    if (spec.name == topics::kLidarPoints) {
      periodic<msg::PointCloud>(spec, [this](msg::PointCloud& c, TimeNs t, uint64_t seq) {
        stamp(c.header(), t, "base_link", seq);
        c.deskewed(false);
        const int n = cfg_.cloud_points;
        for (auto* v : {&c.x(), &c.y(), &c.z(), &c.intensity(), &c.time_offset()}) v->resize(n);
        c.ring().resize(n);
        c.unit().resize(n);
        for (int i = 0; i < n; ++i) {
          const int ring = i % 64;
          const double az = 2 * M_PI * (i / 64) / std::max(1, n / 64);
          const double r = 5.0 + ring * 0.8;
          c.x()[i] = static_cast<float>(r * std::cos(az));
          c.y()[i] = static_cast<float>(r * std::sin(az));
          c.z()[i] = -1.9f;
          c.intensity()[i] = static_cast<float>(std::fabs(c.y()[i]) < 0.1 ? 200 : 20);
          c.ring()[i] = static_cast<uint16_t>(ring);
          c.unit()[i] = 0;
          c.time_offset()[i] = static_cast<float>(-0.1 + 0.1 * az / (2 * M_PI));
        }
      });
    } else if (spec.name == topics::kImu) {
      periodic<msg::Imu>(spec, [this](msg::Imu& m, TimeNs t, uint64_t seq) {
        stamp(m.header(), t, "base_link", seq);
        m.orientation_covariance()[0] = -1;
        m.linear_acceleration().z(9.80665 + noise_(rng_) * 0.02);
        m.angular_velocity().z(noise_(rng_) * 0.001);
      });
    } else if (spec.name == topics::kGnss) {
      periodic<msg::GnssFix>(spec, [this](msg::GnssFix& m, TimeNs t, uint64_t seq) {
        stamp(m.header(), t, "gnss", seq);
        const Motion mo = motion(t);
        m.fix_type(msg::GNSS_SINGLE);
        m.satellites(14);
        m.utm_zone(14);
        m.utm_north(true);
        m.easting(mo.x + noise_(rng_));
        m.northing(mo.y + noise_(rng_));
        m.altitude(mo.z);
        m.position_covariance()[0] = m.position_covariance()[4] = 1.0;
        m.position_covariance()[8] = 4.0;
      });
    } else if (spec.name == topics::kVehicleCommand) {
      periodic<msg::VehicleCommand>(spec, [this](msg::VehicleCommand& m, TimeNs t, uint64_t seq) {
        stamp(m.header(), t, "base_link", seq);
        m.measured_speed(cfg_.speed_mps);
      });
    } else if (spec.name == topics::kLidarPose) {
      periodic<msg::LidarPose>(spec, [this](msg::LidarPose& m, TimeNs t, uint64_t seq) {
        stamp(m.header(), t, "utm", seq);
        m.pose(pose_of(motion(t)));
        m.prior(m.pose());
        for (int i = 0; i < 6; ++i) m.covariance()[i * 7] = 1e-4;
        m.status(msg::STATUS_OK);
        m.hypotheses(8000);
      });
    } else if (spec.name == topics::kEskf) {
      periodic<msg::Pva>(spec, [this](msg::Pva& m, TimeNs t, uint64_t seq) {
        stamp(m.header(), t, "utm", seq);
        const Motion mo = motion(t);
        m.pose(pose_of(mo));
        m.velocity().x(mo.speed);
        for (int i = 0; i < 9; ++i) m.covariance()[i * 10] = 1e-3;
        m.status(msg::STATUS_OK);
      });
    } else if (spec.name == topics::kOutput) {
      periodic<msg::LocalizationOutput>(spec, [this](msg::LocalizationOutput& m, TimeNs t, uint64_t seq) {
        stamp(m.header(), t, "utm", seq);
        const Motion mo = motion(t);
        m.pose(pose_of(mo));
        m.speed(mo.speed);
        m.heading(mo.yaw);
        m.status(msg::STATUS_OK);
      });
    } else if (spec.name == topics::kGroundTruth) {
      periodic<msg::GroundTruth>(spec, [this](msg::GroundTruth& m, TimeNs t, uint64_t seq) {
        stamp(m.header(), t, "utm", seq);
        const Motion mo = motion(t);
        m.pose(pose_of(mo));
        m.twist().linear().x(mo.speed);
        m.odometer(mo.speed * to_seconds(t - t0_));
      });
    } else {
      throw config::ConfigError("<config>", 0, "publish", spec.name + " is published by every node itself");
    }
  }

  template <typename T>
  void count(const TopicSpec& spec) {
    Counter& received = node_.counter(spec.name + " received");
    node_.subscribe<T>(spec.name, spec.qos, [&received](const T&) { received++; });
  }

  void start_subscribing(const TopicSpec& spec) {
    const std::string& n = spec.name;
    if (n == topics::kLidarPoints) count<msg::PointCloud>(spec);
    else if (n == topics::kImu) count<msg::Imu>(spec);
    else if (n == topics::kGnss) count<msg::GnssFix>(spec);
    else if (n == topics::kVehicleCommand) count<msg::VehicleCommand>(spec);
    else if (n == topics::kLidarPose) count<msg::LidarPose>(spec);
    else if (n == topics::kEskf) count<msg::Pva>(spec);
    else if (n == topics::kOutput) count<msg::LocalizationOutput>(spec);
    else if (n == topics::kGroundTruth) count<msg::GroundTruth>(spec);
    else if (n == topics::kDiagnostics) count<msg::Diagnostics>(spec);
  }

  void report() {
    std::string line;
    for (const auto& [key, value] : node_.counters()) {
      line += (line.empty() ? "" : ", ") + key + " " + std::to_string(value);
    }
    LOG_INFO << (line.empty() ? "idle" : line);
  }

  Node& node_;
  const DemoNodeConfig& cfg_;
  TimeNs t0_;
  std::mt19937 rng_{42};
  std::normal_distribution<double> noise_{0.0, 1.0};
};

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  using namespace milepost;
  NodeMainSpec spec{"milepost-demo-node", "demo",
                    "Publishes synthetic traffic on contract topics and counts what it receives.",
                    {}};
  return run_node<DemoNodeConfig>(argc, argv, spec,
                                  [](Node& node, const DemoNodeConfig& cfg, const cli::ArgParser&) {
                                    DemoTraffic traffic(node, cfg);
                                    if (cfg.duration_s > 0) {
                                      node.every(cfg.duration_s, [&node] { node.stop(); });
                                    }
                                    node.spin();
                                    return 0;
                                  });
}
