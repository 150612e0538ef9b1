#include "milepost/lidar_localizer/prior_history.hpp"

#include <cmath>

#include "milepost/common/track.hpp"
#include "milepost/lidar_localizer/messages.hpp"

namespace milepost::lidar_localizer {
namespace {

Prior to_prior(const StateSample& s) {
  Prior p;
  p.position = s.position;
  const Eigen::Vector3d rpy = roll_pitch_yaw(s.orientation);
  p.roll = rpy.x();
  p.pitch = rpy.y();
  p.yaw = rpy.z();
  p.velocity_body = s.orientation.conjugate() * s.velocity_world;
  p.angular_velocity_body = s.angular_velocity_body;
  p.position_std_m = s.position_std_m;
  p.yaw_std_rad = s.yaw_std_rad;
  p.longitudinal_std_m = s.longitudinal_std_m;
  p.lateral_std_m = s.lateral_std_m;
  return p;
}

}  // namespace

StateSample state_from_pva(const msg::Pva& p) {
  StateSample s;
  s.t = from_msg_time(p.header().stamp());
  s.position = {p.pose().position().x(), p.pose().position().y(), p.pose().position().z()};
  const auto& q = p.pose().orientation();
  s.orientation = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized();
  s.velocity_world = {p.velocity().x(), p.velocity().y(), p.velocity().z()};
  s.angular_velocity_body = {p.angular_velocity().x(), p.angular_velocity().y(), p.angular_velocity().z()};
  // Error state order: position, velocity, attitude (9 x 9, row-major).
  s.position_std_m = std::sqrt(std::max(0.0, p.covariance()[0] + p.covariance()[10]));
  s.yaw_std_rad = std::sqrt(std::max(0.0, p.covariance()[80]));
  // The world-frame xy block turned onto the body's horizontal axes.
  const double yaw = roll_pitch_yaw(s.orientation).z();
  const Eigen::Vector2d fwd(std::cos(yaw), std::sin(yaw)), left(-fwd.y(), fwd.x());
  Eigen::Matrix2d xy;
  xy << p.covariance()[0], p.covariance()[1], p.covariance()[9], p.covariance()[10];
  s.longitudinal_std_m = std::sqrt(std::max(0.0, fwd.dot(xy * fwd)));
  s.lateral_std_m = std::sqrt(std::max(0.0, left.dot(xy * left)));
  return s;
}

StateSample state_from_truth(const msg::GroundTruth& g) {
  StateSample s;
  s.t = from_msg_time(g.header().stamp());
  s.position = {g.pose().position().x(), g.pose().position().y(), g.pose().position().z()};
  const auto& q = g.pose().orientation();
  s.orientation = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized();
  s.velocity_world = s.orientation * Eigen::Vector3d(g.twist().linear().x(), g.twist().linear().y(), g.twist().linear().z());
  s.angular_velocity_body = {g.twist().angular().x(), g.twist().angular().y(), g.twist().angular().z()};
  return s;
}

bool PriorHistory::add(const StateSample& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!samples_.empty() && s.t <= samples_.back().t) return false;
  samples_.push_back(s);
  while (samples_.size() > 2 && samples_.back().t - samples_.front().t > keep_ns_) samples_.pop_front();
  return true;
}

TimeNs PriorHistory::newest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return samples_.empty() ? 0 : samples_.back().t;
}

bool PriorHistory::at(TimeNs t, double max_extrapolation_s, Prior* out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (samples_.empty() || t < samples_.front().t) return false;
  if (t >= samples_.back().t) {
    const StateSample& s = samples_.back();
    const double dt = to_seconds(t - s.t);
    if (dt > max_extrapolation_s) return false;
    StateSample e = s;
    e.position += s.velocity_world * dt;
    const Eigen::Vector3d rot = s.angular_velocity_body * dt;
    if (rot.norm() > 0.0) e.orientation = (s.orientation * Eigen::AngleAxisd(rot.norm(), rot.normalized())).normalized();
    *out = to_prior(e);
    return true;
  }
  StateSample m;
  track::at(samples_, t, [](const StateSample& a, const StateSample& b, double f) {
    StateSample blend;
    blend.position = track::lerp(a.position, b.position, f);
    blend.orientation = track::slerp(a.orientation, b.orientation, f);
    blend.velocity_world = track::lerp(a.velocity_world, b.velocity_world, f);
    blend.angular_velocity_body = track::lerp(a.angular_velocity_body, b.angular_velocity_body, f);
    blend.position_std_m = b.position_std_m;  // the uncertainty of the sample after t
    blend.yaw_std_rad = b.yaw_std_rad;
    blend.longitudinal_std_m = b.longitudinal_std_m;
    blend.lateral_std_m = b.lateral_std_m;
    return blend;
  }, &m);
  *out = to_prior(m);
  return true;
}

}  // namespace milepost::lidar_localizer
