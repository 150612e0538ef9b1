#include "milepost/eskf/messages.hpp"

namespace milepost::eskf {
namespace {

Eigen::Vector3d vec(const msg::Vector3& v) { return {v.x(), v.y(), v.z()}; }

msg::Vector3 to_msg(const Eigen::Vector3d& v) {
  msg::Vector3 m;
  m.x(v.x());
  m.y(v.y());
  m.z(v.z());
  return m;
}

}  // namespace

ImuSample imu_from_msg(const msg::Imu& imu) {
  ImuSample s;
  s.t = from_msg_time(imu.header().stamp());
  s.angular_velocity = vec(imu.angular_velocity());
  s.linear_acceleration = vec(imu.linear_acceleration());
  return s;
}

LidarPoseSample lidar_pose_from_msg(const msg::LidarPose& pose) {
  LidarPoseSample s;
  s.t = from_msg_time(pose.header().stamp());
  s.status = pose.status();
  s.position = vec(pose.pose().position());
  const auto& o = pose.pose().orientation();
  s.orientation = Eigen::Quaterniond(o.w(), o.x(), o.y(), o.z());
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
  m.pose().position(to_msg(out.position));
  m.pose().orientation().x(out.orientation.x());
  m.pose().orientation().y(out.orientation.y());
  m.pose().orientation().z(out.orientation.z());
  m.pose().orientation().w(out.orientation.w());
  m.velocity(to_msg(out.velocity));
  m.angular_velocity(to_msg(out.angular_velocity));
  m.linear_acceleration(to_msg(out.linear_acceleration));
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 9; ++j) m.covariance()[static_cast<size_t>(i * 9 + j)] = out.covariance(i, j);
  }
  m.gyro_bias(to_msg(out.gyro_bias));
  m.accel_bias(to_msg(out.accel_bias));
  m.status(out.status.status);
  m.reason(out.status.reason);
  m.lidar_updates_accepted(static_cast<uint32_t>(out.lidar_updates_accepted));
  m.lidar_updates_rejected(static_cast<uint32_t>(out.lidar_updates_rejected));
  m.time_since_lidar(out.status.time_since_lidar_s);
  return m;
}

}  // namespace milepost::eskf
