// milepost-eskf: the ESKF node. Binds milepost_eskf to the topics of the contract:
// /sensors/imu, /localization/lidar_pose, /sensors/gnss and (speed.enabled) /vehicle/command in,
// /localization/eskf (Pva) out, one output per accepted IMU sample; the filter's counters, status
// and learned wheel-speed scale on /diagnostics.
#include "milepost/common/node_main.hpp"
#include "milepost/common/status.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/eskf/eskf.hpp"
#include "milepost/eskf/messages.hpp"

#include <cmath>

namespace milepost {
namespace {

int run(Node& node, const eskf::EskfConfig& cfg, const cli::ArgParser&) {
  eskf::Eskf filter(cfg);
  auto pub = node.advertise<msg::Pva>(topics::kEskf, find_topic(topics::kEskf)->qos);
  std::vector<std::pair<Counter*, size_t>> counters;
  for (const auto& [name, value] : filter.counters().named()) {
    (void)value;
    counters.push_back({&node.counter(name), counters.size()});
  }
  Counter& published = node.counter("pva published");
  auto sync = [&] {
    const auto named = filter.counters().named();
    for (const auto& [c, i] : counters) c->store(static_cast<int64_t>(named[i].second));
  };
  msg::Pva out;
  msg::LocalizationStatus last_status = msg::STATUS_LOST;
  // An IMU burst after a stall must not be dropped: the history replays it in order.
  node.subscribe<msg::Imu>(
      topics::kImu, find_topic(topics::kImu)->qos,
      [&](const msg::Imu& imu) {
        const bool before = filter.started();
        const bool used = on_message(filter, imu);
        if (!before && filter.started()) {
          LOG_INFO << "started from " << (filter.bootstrap_source() == eskf::BootstrapSource::LidarPose ? "a LiDAR pose" : "the GNSS course")
                   << " in UTM zone " << filter.utm_zone();
        }
        if (used && output_message(filter, &out)) {
          if (pub->publish(out)) published++;
          if (out.status() != last_status) {
            LOG_INFO << "status " << status_name(out.status()) << " (reason " << static_cast<int>(out.reason()) << ")";
            last_status = out.status();
          }
        }
        sync();
      },
      200);
  node.subscribe<msg::LidarPose>(topics::kLidarPose, find_topic(topics::kLidarPose)->qos,
                                 [&](const msg::LidarPose& pose) {
                                   on_message(filter, pose);
                                   sync();
                                 });
  node.subscribe<msg::GnssFix>(topics::kGnss, find_topic(topics::kGnss)->qos, [&](const msg::GnssFix& fix) {
    on_message(filter, fix);
    sync();
  });
  if (filter.config().speed.enabled) {
    node.subscribe<msg::VehicleCommand>(topics::kVehicleCommand, find_topic(topics::kVehicleCommand)->qos,
                                        [&](const msg::VehicleCommand& command) {
                                          on_message(filter, command);
                                          sync();
                                        });
  }
  node.every(1.0, [&] {
    const eskf::EskfStatus st = filter.status();
    node.set_value("status", status_name(st.status));
    node.set_value("time_since_lidar_s", std::to_string(st.time_since_lidar_s));
    node.set_value("position_std_m", std::to_string(st.position_std_m));
    node.set_value("yaw_std_deg", std::to_string(st.yaw_std_deg));
    node.set_value("utm_zone", std::to_string(filter.utm_zone()));
    if (filter.started() && filter.config().speed.enabled) {
      // The learned wheel-speed scale: what speed.scale should say on this truck's next start.
      node.set_value("speed_scale", std::to_string(filter.state().k));
      node.set_value("speed_scale_std", std::to_string(std::sqrt(filter.covariance()(eskf::kK, eskf::kK))));
    }
    if (!filter.started()) {
      node.set_health(msg::DIAG_WARN, "waiting for GNSS course or a LiDAR pose to start");
    } else if (st.status == msg::STATUS_OK) {
      node.set_health(msg::DIAG_OK, "tracking");
    } else {
      node.set_health(st.status == msg::STATUS_LOST ? msg::DIAG_ERROR : msg::DIAG_WARN,
                      std::string(status_name(st.status)) + ", reason " + std::to_string(static_cast<int>(st.reason)));
    }
  });
  node.spin();
  return 0;
}

}  // namespace
}  // namespace milepost

int main(int argc, char** argv) {
  milepost::NodeMainSpec spec;
  spec.program = "milepost-eskf";
  spec.component = "eskf";
  spec.summary =
      "Error-state Kalman filter: 100 Hz IMU prediction, delayed LiDAR pose updates at their scan time, GNSS "
      "bootstrap. Subscribes /sensors/imu, /localization/lidar_pose, /sensors/gnss; publishes /localization/eskf.";
  return milepost::run_node<milepost::eskf::EskfConfig>(argc, argv, spec, milepost::run);
}
