#include "milepost/control_ekf/messages.hpp"

#include <milepost/msg/eigen.hpp>

namespace milepost::control_ekf {

using msg::from_eigen;
using msg::to_eigen;

CommandSample command_from_msg(const msg::VehicleCommand& command) {
  CommandSample s;
  s.t = from_msg_time(command.header().stamp());
  s.steering_command = command.steering_command();
  s.acceleration_command = command.acceleration_command();
  return s;
}

EskfSample eskf_from_msg(const msg::Pva& pva) {
  EskfSample s;
  s.t = from_msg_time(pva.header().stamp());
  s.frame_id = pva.header().frame_id();
  s.position = to_eigen(pva.pose().position());
  s.orientation = to_eigen(pva.pose().orientation());
  s.velocity = to_eigen(pva.velocity());
  s.angular_velocity = to_eigen(pva.angular_velocity());
  s.covariance = pva.covariance();
  s.status = pva.status();
  return s;
}

msg::LocalizationOutput to_msg(const ControlOutput& out) {
  msg::LocalizationOutput o;
  o.header().stamp(to_msg_time(out.t));
  o.header().frame_id(out.frame_id);
  o.header().seq(out.seq);
  o.pose().position().x(out.position.x());
  o.pose().position().y(out.position.y());
  o.pose().position().z(out.position.z());
  o.pose().orientation(from_eigen(out.orientation));
  o.speed(out.speed);
  o.heading(out.heading);
  o.yaw_rate(out.yaw_rate);
  o.acceleration(out.acceleration);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) o.covariance()[static_cast<size_t>(i * 6 + j)] = out.covariance(i, j);
  }
  o.status(out.status);
  o.reason(out.reason);
  return o;
}

}  // namespace milepost::control_ekf
