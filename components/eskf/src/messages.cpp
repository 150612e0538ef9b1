#include "milepost/eskf/messages.hpp"

#include <milepost/msg/eigen.hpp>

namespace milepost::eskf {

using msg::from_eigen;
using msg::to_eigen;

ImuSample imu_from_msg(const msg::Imu& imu) {
  ImuSample s;
  s.t = from_msg_time(imu.header().stamp());
  s.angular_velocity = to_eigen(imu.angular_velocity());
  s.linear_acceleration = to_eigen(imu.linear_acceleration());
  return s;
}

LidarPoseSample lidar_pose_from_msg(const msg::LidarPose& pose) {
  LidarPoseSample s;
  s.t = from_msg_time(pose.header().stamp());
  s.status = pose.status();
  s.position = to_eigen(pose.pose().position());
  s.orientation = to_eigen(pose.pose().orientation());
  s.covariance = pose.covariance();
  return s;
}

GnssSample gnss_from_msg(const msg::GnssFix& fix) {
  GnssSample s;
  s.t = from_msg_time(fix.header().stamp());
  s.has_fix = fix.fix_type() != msg::GNSS_NO_FIX;
  s.latitude_deg = fix.latitude();
  s.longitude_deg = fix.longitude();
  s.altitude_m = fix.altitude();
  s.position_covariance = fix.position_covariance();
  return s;
}

SpeedSample speed_from_msg(const msg::VehicleCommand& command) {
  return {from_msg_time(command.header().stamp()), command.measured_speed()};
}

msg::Pva to_msg(const PvaOutput& out) {
  msg::Pva m;
  m.header().stamp(to_msg_time(out.t));
  m.header().frame_id("utm");
  m.header().seq(out.seq);
  m.pose().position(from_eigen(out.position));
  m.pose().orientation(from_eigen(out.orientation));
  m.velocity(from_eigen(out.velocity));
  m.angular_velocity(from_eigen(out.angular_velocity));
  m.linear_acceleration(from_eigen(out.linear_acceleration));
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 9; ++j) m.covariance()[static_cast<size_t>(i * 9 + j)] = out.covariance(i, j);
  }
  m.gyro_bias(from_eigen(out.gyro_bias));
  m.accel_bias(from_eigen(out.accel_bias));
  m.status(out.status.status);
  m.reason(out.status.reason);
  m.lidar_updates_accepted(static_cast<uint32_t>(out.lidar_updates_accepted));
  m.lidar_updates_rejected(static_cast<uint32_t>(out.lidar_updates_rejected));
  m.time_since_lidar(out.status.time_since_lidar_s);
  return m;
}

}  // namespace milepost::eskf
