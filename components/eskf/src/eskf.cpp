#include "milepost/eskf/eskf.hpp"

#include "eskf_internal.hpp"
#include "milepost/common/chi_square.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace milepost::eskf {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using detail::finite;
using detail::kDeg;

std::vector<std::pair<std::string, uint64_t>> EskfCounters::named() const {
  return {{"imu accepted", imu_accepted},
          {"imu rejected invalid", imu_rejected_invalid},
          {"imu rejected duplicate", imu_rejected_duplicate},
          {"imu rejected out of order", imu_rejected_out_of_order},
          {"imu gaps", imu_gaps},
          {"resets", resets},
          {"lidar received", lidar_received},
          {"lidar accepted", lidar_accepted},
          {"lidar rejected gate", lidar_rejected_gate},
          {"lidar rejected too old", lidar_rejected_too_old},
          {"lidar rejected future", lidar_rejected_future},
          {"lidar rejected invalid", lidar_rejected_invalid},
          {"lidar rejected status", lidar_rejected_status},
          {"lidar rejected duplicate", lidar_rejected_duplicate},
          {"lidar before start", lidar_before_start},
          {"lidar after apply time", lidar_after_apply_time},
          {"lidar recoveries", lidar_recoveries},
          {"lidar held for the start", lidar_held_for_start},
          {"lidar accepted horizontal only", lidar_accepted_horizontal},
          {"delayed updates", delayed_updates},
          {"replayed imu steps", replayed_imu_steps},
          {"gnss received", gnss_received},
          {"gnss rejected invalid", gnss_rejected_invalid},
          {"gnss after start", gnss_after_start},
          {"speed accepted", speed_accepted},
          {"speed rejected", speed_rejected}};
}

Eskf::Eskf(EskfConfig config) : config_(std::move(config)) {
  gate_nis_ = config_.lidar.gating ? chi_square_quantile(config_.lidar.gate_probability, 6) : 0.0;
  gate_nis_horizontal_ = config_.lidar.gating ? chi_square_quantile(config_.lidar.gate_probability, 3) : 0.0;
  utm_zone_ = config_.bootstrap.utm_zone;
}

bool Eskf::lidar_offset_on() const {
  return config_.lidar.correlation_time_s > 0.0 && config_.lidar.correlated_fraction > 0.0;
}

bool Eskf::speed_scale_on() const { return config_.speed.enabled && config_.speed.scale_std > 0.0; }

ProcessNoise Eskf::noise() const {
  ProcessNoise q;
  q.gyro_noise_density = config_.imu.gyro_noise_density;
  q.accel_noise_density = config_.imu.accel_noise_density;
  q.gyro_bias_walk = config_.estimate_gyro_bias ? config_.imu.gyro_bias_walk : 0.0;
  q.accel_bias_walk = config_.estimate_accel_bias ? config_.imu.accel_bias_walk : 0.0;
  q.gravity = config_.imu.gravity;
  q.lidar_correlation_time_s = lidar_offset_on() ? config_.lidar.correlation_time_s : 0.0;
  q.speed_scale_walk = speed_scale_on() ? config_.speed.scale_walk : 0.0;
  return q;
}

void Eskf::reset() {
  history_.clear();
  measurements_.clear();
  speeds_.clear();
  fixes_.clear();
  start_poses_.clear();
  held_.clear();
  rejected_innovations_.clear();
  start_offsets_.clear();
  ungated_left_ = 0;
  accepted_before_history_.reset();
  bootstrap_source_ = BootstrapSource::None;
  start_t_ = 0;
  confirmed_ = false;
}

TimeNs Eskf::time() const { return history_.empty() ? 0 : history_.back().t; }
const NominalState& Eskf::state() const { return history_.back().x; }
const ErrorCovariance& Eskf::covariance() const { return history_.back().P; }

void Eskf::start(TimeNs t, const NominalState& x, const ErrorCovariance& P, const Vector3d& gyro,
                 const Vector3d& accel) {
  history_.clear();
  measurements_.clear();
  speeds_.clear();
  Step s;
  s.t = t;
  s.gyro = gyro;
  s.accel = accel;
  s.x = x;
  s.P = P;
  // A bias that is not estimated keeps no variance, so nothing ever corrects it.
  if (!config_.estimate_gyro_bias) {
    s.P.block<3, kErrorDim>(kBg, 0).setZero();
    s.P.block<kErrorDim, 3>(0, kBg).setZero();
  }
  if (!config_.estimate_accel_bias) {
    s.P.block<3, kErrorDim>(kBa, 0).setZero();
    s.P.block<kErrorDim, 3>(0, kBa).setZero();
  }
  // A scalar state (z, k) starts at `variance` unless the caller set one; switched off it keeps
  // none and its neutral value.
  auto scalar_state = [&s](int i, bool on, double variance, double* value, double neutral) {
    if (on && s.P(i, i) > 0.0) return;
    s.P.row(i).setZero();
    s.P.col(i).setZero();
    if (on) {
      s.P(i, i) = variance;
    } else {
      *value = neutral;
    }
  };
  // z, the LiDAR's persistent error in units of each pose's spread: its stationary variance (1).
  scalar_state(kZ, lidar_offset_on(), 1.0, &s.x.z, 0.0);
  // k, the wheel-speed scale.
  scalar_state(kK, speed_scale_on(), config_.speed.scale_std * config_.speed.scale_std, &s.x.k, 1.0);
  history_.push_back(s);
  start_t_ = t;
  confirmed_ = false;
  start_offsets_.clear();
  last_imu_t_ = t;
  accepted_before_history_.reset();
}

bool Eskf::on_imu(const ImuSample& imu) { return on_imu(imu.t, imu.angular_velocity, imu.linear_acceleration); }

bool Eskf::on_imu(TimeNs t, const Vector3d& gyro, const Vector3d& accel) {
  if (!finite(gyro) || !finite(accel)) {
    ++counters_.imu_rejected_invalid;
    return false;
  }
  if (last_imu_t_) {
    if (t == *last_imu_t_) {
      ++counters_.imu_rejected_duplicate;
      return false;
    }
    if (t < *last_imu_t_) {
      ++counters_.imu_rejected_out_of_order;
      return false;
    }
  }
  const std::optional<TimeNs> previous = last_imu_t_;
  last_imu_t_ = t;
  ++counters_.imu_accepted;
  if (started() && previous) {
    const double dt = to_seconds(t - *previous);
    if (dt > config_.imu.reset_gap_s) {
      ++counters_.resets;
      reset();
    } else if (dt > config_.imu.max_dt_s) {
      ++counters_.imu_gaps;
    }
  }
  if (!started()) {
    try_bootstrap(t, gyro, accel);
    release_held_poses(t);
    return true;
  }
  history_.push_back(advance(history_.back(), t, gyro, accel));
  ++output_seq_;
  trim();
  release_held_poses(t);
  return true;
}

void Eskf::release_held_poses(TimeNs t) {
  const TimeNs delay = from_seconds(config_.lidar.apply_delay_s);
  while (!held_.empty() && held_.front().t + delay <= t) {
    const PoseMeasurement m = held_.front();
    held_.pop_front();
    use_pose(m);
  }
}

Eskf::Step Eskf::advance(const Step& from, TimeNs t, const Vector3d& gyro, const Vector3d& accel) {
  Step s;
  s.t = t;
  s.gyro = gyro;
  s.accel = accel;
  s.x = from.x;
  s.P = from.P;
  // The step uses the mean of the samples at its two ends (trapezoidal), also for the parts of
  // a step split at a pose's stamp, so a split changes nothing but where the update lands.
  const Vector3d w = 0.5 * (from.gyro + gyro);
  const Vector3d a = 0.5 * (from.accel + accel);
  const ProcessNoise q = noise();
  TimeNs now = from.t;
  for (PoseMeasurement& m : measurements_) {
    if (m.t <= from.t) continue;
    if (m.t > t) break;
    if (m.t > now) propagate(s.x, s.P, w, a, to_seconds(m.t - now), q);
    now = m.t;
    apply(m, s.x, s.P);
  }
  if (t > now) propagate(s.x, s.P, w, a, to_seconds(t - now), q);
  // Measured speeds stamped within the step, at its end (they come at most every other step;
  // on_speed keeps them out unless speed.enabled).
  auto after = std::upper_bound(speeds_.begin(), speeds_.end(), from.t,
                                [](TimeNs s, const std::pair<TimeNs, double>& m) { return s < m.first; });
  for (; after != speeds_.end() && after->first <= t; ++after) {
    update_speed(s.x, s.P, after->second, config_.speed.std_mps);
  }
  // The road constraint at the multiples of its period that this step reaches (keyed by time, so a
  // replay of the history applies it at the same steps).
  const RoadConstraintConfig& road = config_.road;
  if (road.zero_vertical_velocity) {
    const TimeNs period = from_seconds(1.0 / road.rate_hz);
    if (period > 0 && t / period != from.t / period) {
      update_body_vertical_velocity(s.x, s.P, road.vertical_velocity_std_mps);
    }
  }
  return s;
}

void Eskf::set_outcome(PoseMeasurement& m, Outcome o) {
  if (m.outcome == o) return;
  if (accepted(m.outcome)) --counters_.lidar_accepted;
  if (m.outcome == Outcome::AcceptedHorizontal) --counters_.lidar_accepted_horizontal;
  if (m.outcome == Outcome::Rejected) --counters_.lidar_rejected_gate;
  if (m.outcome == Outcome::Held) --counters_.lidar_held_for_start;
  m.outcome = o;
  if (accepted(o)) ++counters_.lidar_accepted;
  if (o == Outcome::AcceptedHorizontal) ++counters_.lidar_accepted_horizontal;
  if (o == Outcome::Rejected) ++counters_.lidar_rejected_gate;
  if (o == Outcome::Held) ++counters_.lidar_held_for_start;
}

void Eskf::apply(PoseMeasurement& m, NominalState& x, ErrorCovariance& P) {
  const bool first = !m.gated.has_value();  // later calls replay the history: same decisions
  if (first) m.held = hold_for_start_agreement(m, x, P);
  if (first && !m.held) {
    m.gated = counters_.lidar_accepted >= static_cast<uint64_t>(std::max(0, config_.lidar.ungated_updates_after_start));
    const int k = config_.lidar.recover_after_rejections;
    // A run of rejected poses is taken as the filter's error only when each was confident: a flat or
    // multi-modal localizer agreeing with itself is no evidence against the INS.
    if (*m.gated && m.confident && k > 0 && static_cast<int>(rejected_innovations_.size()) >= k) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& d : rejected_innovations_) mean += d / static_cast<double>(rejected_innovations_.size());
      double spread = 0.0;
      for (const auto& d : rejected_innovations_) spread = std::max(spread, (d - mean).norm());
      if (spread <= config_.lidar.recover_spread_m) {
        m.recovery = true;
        ungated_left_ = std::max(1, config_.lidar.ungated_updates_after_start);
        ++counters_.lidar_recoveries;
      }
    }
    if (ungated_left_ > 0) {
      m.gated = false;
      --ungated_left_;
    }
  }
  if (m.held) {
    m.gated = true;  // decided: a replay holds it again
    set_outcome(m, Outcome::Held);
    return;
  }
  m.prior_degraded = covariance_degraded(x, P, config_.status);
  if (m.recovery) {
    // Widen position, velocity and attitude by the innovation (a diagonal: P stays positive).
    const Vector3d d = m.p - x.p;
    const Vector3d theta = so3::log(m.R.transpose() * x.R);
    for (int i = 0; i < 3; ++i) {
      P(kP + i, kP + i) += d(i) * d(i);
      P(kV + i, kV + i) += d(i) * d(i);  // as if the velocity were off by the drift over 1 s
      P(kTheta + i, kTheta + i) += theta(i) * theta(i);
    }
  }
  // The pose's persistent along-road share is measured through z, the rest is white.
  Matrix6d cov = m.cov;
  const Eigen::Vector2d a =
      lidar_offset_on() ? split_persistent(m.cov, m.R, config_.lidar.correlated_fraction, &cov) : Eigen::Vector2d::Zero();
  PoseUpdateResult r = update_pose(x, P, m.p, m.R, cov, *m.gated ? gate_nis_ : 0.0, a);
  Outcome outcome = r.accepted ? Outcome::Accepted : Outcome::Rejected;
  if (!r.accepted && *m.gated) {
    // The height, roll and pitch come from the localizer's ground fit, the position and yaw from
    // its search: a road whose verge changed (mown grass) tilts the fit by 0.2 deg while it
    // reports 0.01, and gating the pose whole threw away its lateral for 10 s on terrain_mow_1
    // (3 m off, across the road). So x/y/yaw are gated on their own (3 dof) and taken alone.
    Matrix6d horizontal = cov;
    for (int i : {2, 3, 4}) {
      horizontal.row(i).setZero();
      horizontal.col(i).setZero();
      horizontal(i, i) = 1e6;  // no information on that axis
    }
    const PoseUpdateResult h = update_pose(x, P, m.p, m.R, horizontal, gate_nis_horizontal_, a);
    if (h.accepted) {
      r = h;
      outcome = Outcome::AcceptedHorizontal;
    }
  }
  set_outcome(m, outcome);
  if (r.accepted && m.confident) confirmed_ = true;
  if (first) {
    if (r.accepted) {
      rejected_innovations_.clear();
    } else if (!m.confident) {
      rejected_innovations_.clear();  // the run of confident disagreement is broken
    } else {
      rejected_innovations_.push_back(r.innovation.head<3>());
      while (static_cast<int>(rejected_innovations_.size()) > std::max(1, config_.lidar.recover_after_rejections)) {
        rejected_innovations_.pop_front();
      }
    }
  }
}

void Eskf::trim() {
  const TimeNs keep_from = history_.back().t - from_seconds(config_.history_s);
  while (history_.size() > 1 && history_[1].t <= keep_from) history_.pop_front();
  // A pose at or before the oldest state can no longer be replayed: its outcome is final.
  while (!measurements_.empty() && measurements_.front().t <= history_.front().t) {
    if (accepted(measurements_.front().outcome)) {
      accepted_before_history_ = std::max(accepted_before_history_.value_or(measurements_.front().t),
                                          measurements_.front().t);
    }
    measurements_.pop_front();
  }
  while (!speeds_.empty() && speeds_.front().first <= history_.front().t) speeds_.pop_front();
}

std::optional<Matrix6d> Eskf::measurement_covariance(const std::array<double, 36>& reported, const Matrix3d& R) const {
  const LidarUpdateConfig& c = config_.lidar;
  Matrix6d cov;
  for (int i = 0; i < 36; ++i) cov(i / 6, i % 6) = reported[static_cast<size_t>(i)];
  const double defaults[6] = {c.default_xy_std_m, c.default_xy_std_m, c.default_z_std_m,
                              c.default_roll_pitch_std_deg * kDeg, c.default_roll_pitch_std_deg * kDeg,
                              c.default_yaw_std_deg * kDeg};
  for (int i = 0; i < 6; ++i) {
    const double d = cov(i, i);
    if (!std::isfinite(d) || d <= 0.0) {
      cov.row(i).setZero();
      cov.col(i).setZero();
      cov(i, i) = defaults[i] * defaults[i];
    }
  }
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      if (!std::isfinite(cov(i, j))) cov(i, j) = 0.0;
    }
  }
  // Symmetrized into a new matrix: written back into cov, the expression would read entries it had
  // already overwritten (an aliased transpose), and a scale other than 1 made the result asymmetric.
  const Matrix6d symmetric = 0.5 * (cov + cov.transpose());
  cov = symmetric * c.covariance_scale;
  const Vector6d axis_scale =
      (Vector6d() << c.covariance_scale_longitudinal, c.covariance_scale_lateral, 1.0, 1.0, 1.0, c.covariance_scale_yaw).finished();
  if ((axis_scale.array() != 1.0).any()) {
    // In the body frame: D C D with D the factors' square roots keeps C positive and its correlations.
    Matrix6d to_body = Matrix6d::Identity();
    if (c.covariance_frame == "world") to_body.block<3, 3>(0, 0) = R.transpose();
    const Matrix6d body = to_body * cov * to_body.transpose();
    const Vector6d d = axis_scale.cwiseSqrt();
    const Matrix6d scaled = d.asDiagonal() * body * d.asDiagonal();
    cov = to_body.transpose() * scaled * to_body;
  }
  const double floor_p = c.min_position_std_m * c.min_position_std_m;
  const double floor_a = (c.min_angle_std_deg * kDeg) * (c.min_angle_std_deg * kDeg);
  for (int i = 0; i < 6; ++i) cov(i, i) = std::max(cov(i, i), i < 3 ? floor_p : floor_a);
  if (c.covariance_frame == "body") {
    // Right perturbation of the pose: the position error is in the body frame.
    Matrix6d T = Matrix6d::Identity();
    T.block<3, 3>(0, 0) = R;
    cov = T * cov * T.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(cov);
  if (eig.info() != Eigen::Success || eig.eigenvalues().minCoeff() <= 0.0) return std::nullopt;
  return cov;
}

bool Eskf::on_lidar_pose(const LidarPoseSample& pose) {
  ++counters_.lidar_received;
  // Status first: a LOST pose may carry no position at all (NaN).
  if (pose.status == msg::STATUS_LOST || (pose.status == msg::STATUS_DEGRADED && !config_.lidar.accept_degraded)) {
    ++counters_.lidar_rejected_status;
    return false;
  }
  const Vector3d& p = pose.position;
  const Eigen::Quaterniond& q = pose.orientation;
  if (!finite(p) || !q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-3) {
    ++counters_.lidar_rejected_invalid;
    return false;
  }
  const Matrix3d R = q.normalized().toRotationMatrix();
  const std::optional<Matrix6d> cov = measurement_covariance(pose.covariance, R);
  if (!cov) {
    ++counters_.lidar_rejected_invalid;
    return false;
  }
  return on_pose(pose.t, p, R, *cov, pose.status == msg::STATUS_OK);
}

bool Eskf::on_pose(TimeNs t, const Vector3d& p, const Matrix3d& R, const Matrix6d& cov, bool confident) {
  PoseMeasurement m;
  m.t = t;
  m.p = p;
  m.R = R;
  m.cov = cov;
  m.confident = confident;
  if (config_.lidar.apply_delay_s > 0.0) {
    if (!last_imu_t_ || t + from_seconds(config_.lidar.apply_delay_s) > *last_imu_t_) {
      auto at = std::upper_bound(held_.begin(), held_.end(), t, [](TimeNs s, const PoseMeasurement& h) { return s < h.t; });
      held_.insert(at, m);
      if (held_.size() > 64) {  // no IMU for seconds: the oldest could never be replayed anyway
        held_.pop_front();
        ++counters_.lidar_rejected_too_old;
      }
      return true;  // its outcome is counted when it is applied
    }
    ++counters_.lidar_after_apply_time;
  }
  return use_pose(m);
}

bool Eskf::use_pose(const PoseMeasurement& pose) {
  const TimeNs t = pose.t;
  if (!started()) {
    ++counters_.lidar_before_start;
    if (!config_.bootstrap.use_lidar_pose) return false;
    start_poses_.push_back(pose);
    while (start_poses_.size() > 4) start_poses_.pop_front();
    return true;
  }
  if (t <= history_.front().t) {
    ++counters_.lidar_rejected_too_old;
    return false;
  }
  if (t > history_.back().t + from_seconds(config_.lidar.max_future_s)) {
    ++counters_.lidar_rejected_future;
    return false;
  }
  auto at = std::lower_bound(measurements_.begin(), measurements_.end(), t,
                             [](const PoseMeasurement& m, TimeNs s) { return m.t < s; });
  if (at != measurements_.end() && at->t == t) {
    ++counters_.lidar_rejected_duplicate;
    return false;
  }
  measurements_.insert(at, pose);
  if (t > history_.back().t) return true;  // applied when the IMU reaches it
  ++counters_.delayed_updates;
  replay_from(t);
  return true;
}

void Eskf::replay_from(TimeNs t) {
  // Rewind to the last state before t and replay every later IMU step.
  size_t k = history_.size() - 1;
  while (k > 0 && history_[k].t >= t) --k;
  std::vector<Step> later(history_.begin() + static_cast<std::ptrdiff_t>(k) + 1, history_.end());
  history_.erase(history_.begin() + static_cast<std::ptrdiff_t>(k) + 1, history_.end());
  for (const Step& s : later) {
    history_.push_back(advance(history_.back(), s.t, s.gyro, s.accel));
    ++counters_.replayed_imu_steps;
  }
}

bool Eskf::on_speed(TimeNs t, double speed_mps) {
  if (!config_.speed.enabled) return false;
  // Not before LiDAR poses have confirmed a GNSS start: the course's heading error would turn the
  // speed's correction across the road.
  const bool unconfirmed_course = bootstrap_source_ == BootstrapSource::GnssCourse && !confirmed_;
  if (!started() || unconfirmed_course || !std::isfinite(speed_mps) || speed_mps < config_.speed.min_speed_mps ||
      t <= history_.front().t) {
    ++counters_.speed_rejected;
    return false;
  }
  auto at = std::upper_bound(speeds_.begin(), speeds_.end(), t,
                             [](TimeNs s, const std::pair<TimeNs, double>& m) { return s < m.first; });
  speeds_.insert(at, {t, speed_mps});
  ++counters_.speed_accepted;
  if (t <= history_.back().t) replay_from(t);  // late: the steps since its stamp take it in
  return true;
}

TimeNs Eskf::last_accepted_time() const {
  std::optional<TimeNs> last = accepted_before_history_;
  for (const PoseMeasurement& m : measurements_) {
    if (accepted(m.outcome)) last = std::max(last.value_or(m.t), m.t);
  }
  return last.value_or(start_t_);
}

bool Eskf::output(PvaOutput* out) const {
  if (!started()) return false;
  const Step& s = history_.back();
  PvaOutput& o = *out;
  o.t = s.t;
  o.seq = output_seq_;
  o.position = s.x.p;
  o.orientation = Eigen::Quaterniond(s.x.R);
  o.velocity = s.x.v;
  o.angular_velocity = s.gyro - s.x.bg;
  o.linear_acceleration = s.accel - s.x.ba;
  o.covariance = s.P.topLeftCorner<9, 9>();
  o.gyro_bias = s.x.bg;
  o.accel_bias = s.x.ba;
  o.status = status();
  o.lidar_updates_accepted = counters_.lidar_accepted;
  o.lidar_updates_rejected = counters_.lidar_rejected();
  return true;
}

bool Eskf::state_at(TimeNs t, NominalState* out) const {
  if (!started() || t < history_.front().t || t > history_.back().t) return false;
  size_t k = history_.size() - 1;
  while (k > 0 && history_[k - 1].t >= t) --k;
  if (history_[k].t == t || k == 0) {
    *out = history_[k].x;
    return true;
  }
  const Step& a = history_[k - 1];
  const Step& b = history_[k];
  const double u = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  *out = a.x;
  out->p = a.x.p + u * (b.x.p - a.x.p);
  out->v = a.x.v + u * (b.x.v - a.x.v);
  out->R = a.x.R * so3::exp(u * so3::log(a.x.R.transpose() * b.x.R));
  out->bg = a.x.bg + u * (b.x.bg - a.x.bg);
  out->ba = a.x.ba + u * (b.x.ba - a.x.ba);
  return true;
}

}  // namespace milepost::eskf
