// The ESKF's start: GNSS fixes and the first LiDAR poses give the initial state (bootstrap), and a
// start from the GNSS course waits for LiDAR poses that agree before it is confirmed.
#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "eskf_internal.hpp"
#include "milepost/eskf/eskf.hpp"

namespace milepost::eskf {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using detail::kDeg;

namespace {

// Roll and pitch from the specific force of a vehicle that is not accelerating much.
Matrix3d levelled(const Vector3d& f, double yaw) {
  const double roll = std::atan2(f.y(), f.z());
  const double pitch = std::atan2(-f.x(), std::hypot(f.y(), f.z()));
  return (Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace

// The offsets of poses of the same place differ by their own errors and by the filter's drift
// between them: the velocity's uncertainty times the time apart (a GNSS course leaves the velocity
// off by speed times its error, 0.5 m/s across the road at 2 deg and 14 m/s).
bool Eskf::hold_for_start_agreement(const PoseMeasurement& m, const NominalState& x, const ErrorCovariance& P) {
  const size_t k = static_cast<size_t>(std::max(1, config_.lidar.start_agreement_poses));
  if (k <= 1 || confirmed_ || bootstrap_source_ != BootstrapSource::GnssCourse || !m.confident) return false;
  start_offsets_.push_back({m.t, m.p.head<2>() - x.p.head<2>(), m.cov.block<2, 2>(0, 0), P.block<2, 2>(kV, kV)});
  while (start_offsets_.size() > k) start_offsets_.pop_front();
  if (start_offsets_.size() < k) return true;
  constexpr double kChi2TwoDof99 = 9.2103;
  for (size_t i = 0; i < k; ++i) {
    for (size_t j = i + 1; j < k; ++j) {
      const Eigen::Vector2d diff = start_offsets_[i].d - start_offsets_[j].d;
      if (diff.norm() <= config_.lidar.start_agreement_floor_m) continue;
      const double dt = to_seconds(start_offsets_[j].t - start_offsets_[i].t);
      const Eigen::Matrix2d c = start_offsets_[i].cov + start_offsets_[j].cov + start_offsets_[j].velocity_cov * dt * dt;
      if (diff.dot(c.ldlt().solve(diff)) > kChi2TwoDof99) return true;
    }
  }
  return false;
}

bool Eskf::on_gnss(const GnssSample& fix) {
  ++counters_.gnss_received;
  if (!fix.has_fix || !std::isfinite(fix.altitude_m)) {
    ++counters_.gnss_rejected_invalid;
    return false;
  }
  if (started()) {  // GNSS only bootstraps: no projection for a fix that is not used
    ++counters_.gnss_after_start;
    return false;
  }
  UtmPoint utm;
  if (!to_utm(fix.latitude_deg, fix.longitude_deg, utm_zone_, &utm)) {
    ++counters_.gnss_rejected_invalid;
    return false;
  }
  utm_zone_ = utm.zone;
  const auto& c = fix.position_covariance;
  auto std_or = [](double var, double fallback) { return std::isfinite(var) && var > 0.0 ? std::sqrt(var) : fallback; };
  Fix f;
  f.t = fix.t;
  f.p = Vector3d(utm.easting, utm.northing, fix.altitude_m);
  f.h_std = std_or(std::max(c[0], c[4]), config_.bootstrap.default_horizontal_std_m);
  f.v_std = std_or(c[8], config_.bootstrap.default_vertical_std_m);
  if (!fixes_.empty() && f.t <= fixes_.back().t) {
    ++counters_.gnss_rejected_invalid;
    return false;
  }
  fixes_.push_back(f);
  const TimeNs max_age = from_seconds(config_.bootstrap.max_fix_age_s);
  while (fixes_.size() > 1 && fixes_.back().t - fixes_.front().t > max_age) fixes_.pop_front();
  return true;
}

bool Eskf::try_bootstrap(TimeNs t, const Vector3d& gyro, const Vector3d& accel) {
  const BootstrapConfig& b = config_.bootstrap;
  const TimeNs max_age = from_seconds(b.max_fix_age_s);
  auto fresh = [&](TimeNs s) { return s <= t && t - s <= max_age; };

  // Velocity from the two fixes furthest apart in the window (GNSS has no velocity field).
  std::optional<Vector3d> v;
  Vector3d v_std = Vector3d::Zero();
  double course = 0.0, course_std = 0.0;
  bool have_course = false;
  if (fixes_.size() >= 2 && fresh(fixes_.back().t)) {
    const Fix& f0 = fixes_.front();
    const Fix& f1 = fixes_.back();
    const double dt = to_seconds(f1.t - f0.t);
    const Vector3d d = f1.p - f0.p;
    v = d / dt;
    v_std = Vector3d(f1.h_std, f1.h_std, f1.v_std) * std::sqrt(2.0) / dt;
    const double dist = d.head<2>().norm();
    if (dist >= b.min_course_distance_m) {
      have_course = true;
      course = std::atan2(d.y(), d.x());
      course_std = std::max(std::sqrt(2.0) * f1.h_std / dist, b.min_yaw_std_deg * kDeg);
    }
  }
  // Poses may arrive ahead of the IMU sample of their stamp: those wait; stale ones go.
  while (!start_poses_.empty() && t - start_poses_.front().t > max_age) start_poses_.pop_front();
  std::vector<const PoseMeasurement*> usable;
  for (const PoseMeasurement& m : start_poses_) {
    if (m.t <= t) usable.push_back(&m);
  }
  // Two poses give a far better velocity than metre-level fixes a second apart.
  if (usable.size() >= 2) {
    const PoseMeasurement& a = *usable[usable.size() - 2];
    const PoseMeasurement& c = *usable.back();
    const double dt = to_seconds(c.t - a.t);
    if (dt > 0.0) {
      v = (c.p - a.p) / dt;
      const Vector3d s = (a.cov.diagonal().head<3>() + c.cov.diagonal().head<3>()).cwiseSqrt();
      v_std = s / dt;
    }
  }
  if (!v) return false;

  NominalState x;
  x.k = config_.speed.scale;
  ErrorCovariance P = ErrorCovariance::Zero();
  TimeNs t_source = 0;
  if (!usable.empty()) {
    const PoseMeasurement& m = *usable.back();
    x.p = m.p;
    x.R = m.R;
    P.block<3, 3>(kP, kP) = m.cov.block<3, 3>(0, 0);
    P.block<3, 3>(kTheta, kTheta) = m.cov.block<3, 3>(3, 3);
    P.block<3, 3>(kP, kTheta) = m.cov.block<3, 3>(0, 3);
    P.block<3, 3>(kTheta, kP) = m.cov.block<3, 3>(3, 0);
    // The pose's persistent error is in the start's position and in the poses that follow.
    const Eigen::Vector2d a = lidar_offset_on()
                                  ? split_persistent(m.cov, m.R, config_.lidar.correlated_fraction, nullptr)
                                  : Eigen::Vector2d::Zero();
    if (!a.isZero()) {
      P(kZ, kZ) = 1.0;
      P.block<2, 1>(kP, kZ) = a;
      P.block<1, 2>(kZ, kP) = a.transpose();
    }
    t_source = m.t;
    bootstrap_source_ = BootstrapSource::LidarPose;
  } else if (have_course) {
    const Fix& f = fixes_.back();
    x.p = f.p;
    x.R = levelled(accel, course);
    P.block<3, 3>(kP, kP) = Vector3d(f.h_std * f.h_std, f.h_std * f.h_std, f.v_std * f.v_std).asDiagonal();
    const double rp = b.roll_pitch_std_deg * kDeg;
    P.block<3, 3>(kTheta, kTheta) = Vector3d(rp * rp, rp * rp, course_std * course_std).asDiagonal();
    t_source = f.t;
    bootstrap_source_ = BootstrapSource::GnssCourse;
  } else {
    return false;
  }
  // From the source's stamp to this IMU sample at the measured velocity.
  const double lag = to_seconds(t - t_source);
  x.v = *v;
  x.p += *v * lag;
  P.block<3, 3>(kV, kV) = v_std.cwiseProduct(v_std).asDiagonal();
  if (bootstrap_source_ == BootstrapSource::GnssCourse) {
    // The heading is the velocity's course: an error of the one is the other's, so a pose that
    // corrects the yaw turns the velocity with it (without this the velocity keeps the course's
    // error, speed x course error across the road, and the position drifts off between poses).
    const double speed = v->head<2>().norm(), var = course_std * course_std;
    const Vector3d across(-std::sin(course), std::cos(course), 0.0);
    const double need = speed * speed * var - across.dot(P.block<3, 3>(kV, kV) * across);
    if (need > 0.0) P.block<3, 3>(kV, kV) += need * across * across.transpose();  // stays positive semi-definite
    P.block<3, 1>(kV, kTheta + 2) = speed * var * across;
    P.block<1, 3>(kTheta + 2, kV) = speed * var * across.transpose();
  }
  P.block<3, 3>(kP, kP) += (v_std * lag).cwiseProduct(v_std * lag).asDiagonal();
  const double sg = config_.imu.gyro_bias_init_std, sa = config_.imu.accel_bias_init_std;
  P.block<3, 3>(kBg, kBg) = Matrix3d::Identity() * sg * sg;
  P.block<3, 3>(kBa, kBa) = Matrix3d::Identity() * sa * sa;
  start(t, x, P, gyro, accel);
  if (bootstrap_source_ == BootstrapSource::LidarPose) confirmed_ = usable.back()->confident;
  fixes_.clear();
  // Poses stamped after the start (they arrived ahead of the IMU) are regular updates.
  std::deque<PoseMeasurement> ahead;
  ahead.swap(start_poses_);
  for (const PoseMeasurement& m : ahead) {
    if (m.t > t) on_pose(m.t, m.p, m.R, m.cov, m.confident);
  }
  return true;
}

}  // namespace milepost::eskf
