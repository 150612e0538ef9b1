#pragma once
// The ESKF's samples from the IDL messages (idl/Sensors.idl, idl/Localization.idl, idl/Vehicle.idl)
// and its output as /localization/eskf's Pva: the one place where the filter meets the messages.
#include <milepost/msg/types.hpp>

#include "milepost/eskf/eskf.hpp"

namespace milepost::eskf {

ImuSample imu_from_msg(const msg::Imu& imu);
LidarPoseSample lidar_pose_from_msg(const msg::LidarPose& pose);
GnssSample gnss_from_msg(const msg::GnssFix& fix);

// The command's measured speed for Eskf::on_speed.
struct SpeedSample {
  TimeNs t = 0;
  double speed_mps = 0.0;
};
SpeedSample speed_from_msg(const msg::VehicleCommand& command);

// Header frame "utm", stamped at out.t, sequence out.seq.
msg::Pva to_msg(const PvaOutput& out);

// Feeds a message through its conversion: what the node and the offline runner do with each.
inline bool on_message(Eskf& f, const msg::Imu& m) { return f.on_imu(imu_from_msg(m)); }
inline bool on_message(Eskf& f, const msg::LidarPose& m) { return f.on_lidar_pose(lidar_pose_from_msg(m)); }
inline bool on_message(Eskf& f, const msg::GnssFix& m) { return f.on_gnss(gnss_from_msg(m)); }
inline bool on_message(Eskf& f, const msg::VehicleCommand& m) {
  const SpeedSample s = speed_from_msg(m);
  return f.on_speed(s.t, s.speed_mps);
}
// The filter's output as a message; false before the start.
inline bool output_message(const Eskf& f, msg::Pva* out) {
  PvaOutput o;
  if (!f.output(&o)) return false;
  *out = to_msg(o);
  return true;
}

}  // namespace milepost::eskf
