#include "milepost/evaluation/offline_pipeline.hpp"

#include "milepost/common/topics.hpp"
#include "milepost/control_ekf/control_ekf.hpp"
#include "milepost/control_ekf/truck_model.hpp"
#include "milepost/eskf/eskf.hpp"
#include "milepost/lidar_localizer/messages.hpp"
#include "milepost/lidar_localizer/prior_history.hpp"
#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/record/contract_writer.hpp"

#include <milepost/msg/serialization.hpp>

#include <cmath>
#include <deque>

namespace milepost::evaluation {

using namespace lidar_localizer;

OfflineStats run_offline(const OfflineInputs& in, const std::function<void(const OfflineStats&)>& progress) {
  OfflineStats st;
  DirectoryTileSource tiles(in.localizer.map_dir);
  LidarLocalizer localizer(in.localizer.localizer, tiles.grid(), tiles);
  eskf::Eskf filter(in.eskf);
  control_ekf::ControlEkf cekf(control_ekf::load_truck_model(in.control_ekf_model), in.control_ekf.filter);
  PriorHistory history;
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

  // A scan is localized once the ESKF has passed its stamp, with the prior the node would get.
  auto localize_ready = [&](bool flush) {
    while (!pending.empty()) {
      const msg::PointCloud& cloud = pending.front();
      const TimeNs stamp = from_msg_time(cloud.header().stamp());
      if (!flush && history.newest() < stamp) return;
      Prior prior;
      Eigen::Vector2d uncertainty = Eigen::Vector2d::Zero();
      if (!history.at(stamp, in.localizer.max_prior_extrapolation_s, &prior, &uncertainty)) {
        ++st.scans_without_prior;
        pending.pop_front();
        continue;
      }
      prior.position_std_m = uncertainty.x();
      prior.yaw_std_rad = uncertainty.y();
      const bool wide = uncertainty.x() > in.localizer.wide_search_position_std_m ||
                        uncertainty.y() > in.localizer.wide_search_yaw_std_deg * M_PI / 180.0;
      if (wide) ++st.wide_searches;
      const LocalizationResult r = localizer.localize(scan_from_msg(cloud), prior, static_cast<uint64_t>(stamp), wide);
      st.localizer_ms_total += r.times.total_ms;
      fill_lidar_pose(r, prior, cloud.header(), 0, &lidar_pose);
      // Timing fields are wall clock: zero them so the output does not depend on the machine.
      lidar_pose.preprocess_ms(0.0);
      lidar_pose.optimization_ms(0.0);
      lidar_pose.sampling_ms(0.0);
      lidar_pose.total_ms(0.0);
      out.write(topics::kLidarPose, std::max(stamp, history.newest()), lidar_pose);
      ++st.lidar_poses;
      ++st.scans_localized;
      (r.status == Status::Ok ? st.lidar_ok : r.status == Status::Degraded ? st.lidar_degraded : st.lidar_lost)++;
      filter.on_lidar_pose(lidar_pose);
      pending.pop_front();
    }
  };

  reader.read_messages(opt, [&](const mcap::MessageView& v) {
    const std::string& topic = v.channel.topic;
    const TimeNs t = static_cast<TimeNs>(v.message.log_time);
    if (first < 0) first = t;
    if (in.duration_s > 0.0 && to_seconds(t - first) > in.duration_s) return false;
    const std::string what = "a " + topic + " message in " + in.recording;
    if (topic == topics::kImu) {
      msg::deserialize(v.message.data, imu, what);
      ++st.imu;
      if (filter.on_imu(imu) && filter.output(&pva)) {
        const TimeNs ts = from_msg_time(pva.header().stamp());
        out.write(topics::kEskf, ts, pva);
        ++st.eskf_states;
        StateSample s;
        s.t = ts;
        s.position = {pva.pose().position().x(), pva.pose().position().y(), pva.pose().position().z()};
        const auto& q = pva.pose().orientation();
        s.orientation = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized();
        s.velocity_world = {pva.velocity().x(), pva.velocity().y(), pva.velocity().z()};
        s.angular_velocity_body = {pva.angular_velocity().x(), pva.angular_velocity().y(), pva.angular_velocity().z()};
        s.position_std_m = std::sqrt(std::max(0.0, pva.covariance()[0] + pva.covariance()[10]));
        s.yaw_std_rad = std::sqrt(std::max(0.0, pva.covariance()[80]));
        history.add(s);
        if (cekf.on_eskf(pva) && cekf.output(&output)) {
          out.write(topics::kOutput, ts, output);
          ++st.outputs;
        }
        localize_ready(false);
      }
    } else if (topic == topics::kLidarPoints) {
      pending.emplace_back();
      msg::deserialize(v.message.data, pending.back(), what);
      ++st.scans;
      if (!filter.started()) {  // no prior yet, as for the node
        ++st.scans_without_prior;
        pending.pop_back();
      }
    } else if (topic == topics::kGnss) {
      msg::deserialize(v.message.data, gnss, what);
      ++st.gnss;
      filter.on_gnss(gnss);
    } else if (topic == topics::kVehicleCommand) {
      msg::deserialize(v.message.data, command, what);
      ++st.commands;
      cekf.on_command(command);
    }
    if (progress && st.imu % 1000 == 0 && topic == topics::kImu) progress(st);
    return true;
  });
  localize_ready(true);
  out.close();
  return st;
}

}  // namespace milepost::evaluation
