#include "milepost/evaluation/offline_pipeline.hpp"

#include "milepost/common/config.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/control_ekf/control_ekf.hpp"
#include "milepost/control_ekf/messages.hpp"
#include "milepost/control_ekf/truck_model.hpp"
#include "milepost/eskf/eskf.hpp"
#include "milepost/eskf/messages.hpp"
#include "milepost/lidar_localizer/messages.hpp"
#include "milepost/lidar_localizer/scan_localizer.hpp"
#include "milepost/lidar_localizer/tile_source.hpp"
#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/record/contract_writer.hpp"

#include <milepost/msg/serialization.hpp>

#include <cmath>
#include <deque>
#include <map>

namespace milepost::evaluation {

using namespace lidar_localizer;

OfflineInputs load_offline_configs(const std::string& localizer_config, const std::string& eskf_config,
                                   const std::string& control_ekf_config, const std::vector<std::string>& overrides) {
  std::map<std::string, std::vector<std::string>> sets{{"lidar_localizer", {}}, {"eskf", {}}, {"control_ekf", {}}};
  for (const std::string& s : overrides) {
    const auto dot = s.find('.');
    const auto it = dot == std::string::npos ? sets.end() : sets.find(s.substr(0, dot));
    if (it == sets.end()) {
      throw std::invalid_argument(s + ": must be COMPONENT.KEY=VALUE, COMPONENT one of lidar_localizer, eskf, control_ekf");
    }
    it->second.push_back(s.substr(dot + 1));
  }
  OfflineInputs in;
  in.localizer = config::load<lidar_localizer::LidarLocalizerNodeConfig>(localizer_config, sets["lidar_localizer"]);
  in.eskf = config::load<eskf::EskfConfig>(eskf_config, sets["eskf"]);
  in.control_ekf = config::load<control_ekf::ControlEkfNodeConfig>(control_ekf_config, sets["control_ekf"]);
  in.control_ekf_model = control_ekf::resolve_model_path(in.control_ekf.model_file, control_ekf_config);
  return in;
}

OfflineStats run_offline(const OfflineInputs& in, const std::function<void(const OfflineStats&)>& progress) {
  OfflineStats st;
  DirectoryTileSource tiles(in.localizer.map_dir);
  ScanLocalizer scans(in.localizer, tiles.grid(), tiles);
  eskf::Eskf filter(in.eskf);
  control_ekf::ControlEkf cekf(control_ekf::load_truck_model(in.control_ekf_model), in.control_ekf.filter);
  record::ContractWriter out(in.output);

  mcap::IndexedReader reader(in.recording);
  mcap::ReadMessagesOptions opt;
  opt.topics = {topics::kImu, topics::kLidarPoints, topics::kGnss, topics::kVehicleCommand};
  std::deque<msg::PointCloud> pending;
  msg::Imu imu;
  msg::GnssFix gnss;
  msg::VehicleCommand command;
  msg::Pva pva;
  msg::LocalizationOutput output;
  msg::LidarPose lidar_pose;
  TimeNs first = -1;

  // Each LiDAR pose is written and goes back into the ESKF, as the node's does.
  auto publish = [&](TimeNs log_time) {
    out.write(topics::kLidarPose, log_time, lidar_pose);
    ++st.lidar_poses;
    on_message(filter, lidar_pose);
  };
  // A scan without a prior is answered LOST / NO_PRIOR (in lidar_pose), as the node answers it.
  auto answered_without_prior = [&](TimeNs log_time) {
    ++st.scans_without_prior;
    ++st.lidar_lost;
    publish(log_time);
  };

  // A scan is localized once the ESKF has passed its stamp, with the prior the node would get,
  // through the node's own per-scan path.
  auto localize_ready = [&](bool flush) {
    while (!pending.empty()) {
      const msg::PointCloud& cloud = pending.front();
      const TimeNs stamp = from_msg_time(cloud.header().stamp());
      if (!flush && scans.history().newest() < stamp) return;
      const ScanOutcome o = scans.process(cloud, 0, &lidar_pose);
      const TimeNs log_time = std::max(stamp, scans.history().newest());
      if (!o.has_prior) {
        answered_without_prior(log_time);
        pending.pop_front();
        continue;
      }
      if (o.wide_search) ++st.wide_searches;
      st.localizer_ms_total += o.total_ms;
      // Timing fields are wall clock: zero them so the output does not depend on the machine.
      lidar_pose.preprocess_ms(0.0);
      lidar_pose.optimization_ms(0.0);
      lidar_pose.sampling_ms(0.0);
      lidar_pose.total_ms(0.0);
      ++st.scans_localized;
      (o.status == msg::STATUS_OK ? st.lidar_ok : o.status == msg::STATUS_DEGRADED ? st.lidar_degraded : st.lidar_lost)++;
      publish(log_time);
      pending.pop_front();
    }
  };

  // Error context per topic, made once rather than per message.
  std::map<std::string, std::string> contexts;
  for (const std::string& topic : opt.topics) contexts[topic] = "a " + topic + " message in " + in.recording;
  auto context = [&contexts](const std::string& topic) -> const std::string& { return contexts.at(topic); };
  reader.read_messages(opt, [&](const mcap::MessageView& v) {
    const std::string& topic = v.channel.topic;
    const TimeNs t = static_cast<TimeNs>(v.message.log_time);
    if (first < 0) first = t;
    if (in.duration_s > 0.0 && to_seconds(t - first) > in.duration_s) return false;
    if (topic == topics::kImu) {
      msg::deserialize(v.message.data, imu, context(topic));
      ++st.imu;
      const bool used = on_message(filter, imu);
      if (used && in.after_imu) in.after_imu(filter, imu);
      if (used && output_message(filter, &pva)) {
        const TimeNs ts = from_msg_time(pva.header().stamp());
        out.write(topics::kEskf, ts, pva);
        ++st.eskf_states;
        scans.history().add(state_from_pva(pva));
        if (on_message(cekf, pva) && output_message(cekf, &output)) {
          out.write(topics::kOutput, ts, output);
          ++st.outputs;
        }
        localize_ready(false);
      }
    } else if (topic == topics::kLidarPoints) {
      pending.emplace_back();
      msg::deserialize(v.message.data, pending.back(), context(topic));
      ++st.scans;
      if (!filter.started()) {  // no prior yet, as for the node
        fill_unlocalized_lidar_pose(pending.back().header(), msg::REASON_NO_PRIOR, scans.mode(), 0, &lidar_pose);
        answered_without_prior(t);
        pending.pop_back();
      }
    } else if (topic == topics::kGnss) {
      msg::deserialize(v.message.data, gnss, context(topic));
      ++st.gnss;
      on_message(filter, gnss);
    } else if (topic == topics::kVehicleCommand) {
      msg::deserialize(v.message.data, command, context(topic));
      ++st.commands;
      on_message(cekf, command);
      on_message(filter, command);
    }
    if (progress && st.imu % 1000 == 0 && topic == topics::kImu) progress(st);
    return true;
  });
  localize_ready(true);
  out.close();
  return st;
}

}  // namespace milepost::evaluation
