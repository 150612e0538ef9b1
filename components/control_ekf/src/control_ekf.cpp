#include "milepost/control_ekf/control_ekf.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace milepost::control_ekf {
namespace {

bool finite(std::initializer_list<double> values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

void ControlEkfConfig::describe(config::Schema<ControlEkfConfig>& s) {
  s.field("position_sigma_m", &ControlEkfConfig::position_sigma_m,
          "white noise of one ESKF sample's position (its error itself is the ESKF's covariance), m")
      .range(1e-4, 10.0);
  s.field("speed_sigma_mps", &ControlEkfConfig::speed_sigma_mps, "white noise of one ESKF sample's speed, m/s")
      .range(1e-4, 10.0);
  s.field("heading_sigma_rad", &ControlEkfConfig::heading_sigma_rad, "white noise of one ESKF sample's heading, rad")
      .range(1e-6, 1.0);
  s.field("yaw_rate_sigma_radps", &ControlEkfConfig::yaw_rate_sigma_radps,
          "noise of the ESKF's yaw rate as a measurement of r (0: not used), rad/s")
      .range(0.0, 1.0);
  s.field("steering_noise", &ControlEkfConfig::steering_noise, "input noise on the steering command, rad/sqrt(s)")
      .range(0.0, 1.0);
  s.field("acceleration_noise", &ControlEkfConfig::acceleration_noise,
          "input noise on the acceleration command, m/s^2/sqrt(s)")
      .range(0.0, 100.0);
  s.field("position_noise", &ControlEkfConfig::position_noise, "state noise on x, y, m/sqrt(s)").range(0.0, 100.0);
  s.field("speed_noise", &ControlEkfConfig::speed_noise, "state noise on v, m/s/sqrt(s)").range(0.0, 100.0);
  s.field("heading_noise", &ControlEkfConfig::heading_noise, "state noise on psi, rad/sqrt(s)").range(0.0, 10.0);
  s.field("yaw_rate_noise", &ControlEkfConfig::yaw_rate_noise, "state noise on r, rad/s/sqrt(s)").range(0.0, 10.0);
  s.field("acceleration_state_noise", &ControlEkfConfig::acceleration_state_noise, "state noise on a, m/s^2/sqrt(s)")
      .range(0.0, 100.0);
  s.field("initial_yaw_rate_sigma", &ControlEkfConfig::initial_yaw_rate_sigma, "initial std dev of r, rad/s")
      .range(1e-6, 10.0);
  s.field("initial_acceleration_sigma", &ControlEkfConfig::initial_acceleration_sigma,
          "initial std dev of a, m/s^2")
      .range(1e-6, 100.0);
  s.field("course_min_speed_mps", &ControlEkfConfig::course_min_speed_mps,
          "from this speed on the ESKF velocity's direction measures psi + beta, m/s")
      .range(0.1, 50.0);
  s.field("course_sigma_rad", &ControlEkfConfig::course_sigma_rad,
          "white noise of one ESKF sample's velocity direction, rad")
      .range(1e-6, 1.0);
  s.field("sideslip_noise", &ControlEkfConfig::sideslip_noise, "random-walk density of the sideslip, rad/sqrt(s)")
      .range(0.0, 1.0);
  s.field("deviation_covariance_scale", &ControlEkfConfig::deviation_covariance_scale,
          "factor on the filter's own covariance (its deviation from the ESKF) in the published one")
      .range(0.0, 100.0);
  s.field("initial_sideslip_sigma", &ControlEkfConfig::initial_sideslip_sigma,
          "initial std dev of the sideslip when the first sample has no course, rad")
      .range(1e-6, 1.0);
  s.field("max_step_s", &ControlEkfConfig::max_step_s, "longest prediction step, s").range(1e-4, 0.1);
  s.field("command_timeout_s", &ControlEkfConfig::command_timeout_s,
          "no command for this long: status DEGRADED, s")
      .range(0.01, 60.0);
  s.field("reset_distance_m", &ControlEkfConfig::reset_distance_m,
          "position innovation that re-initializes the filter, m")
      .range(0.1, 1000.0);
}


void quaternion_to_rpy(const Eigen::Quaterniond& q, double* roll, double* pitch, double* yaw) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  *roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  *pitch = std::asin(std::clamp(2.0 * (w * y - z * x), -1.0, 1.0));
  *yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

Eigen::Quaterniond rpy_to_quaternion(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll / 2), sr = std::sin(roll / 2);
  const double cp = std::cos(pitch / 2), sp = std::sin(pitch / 2);
  const double cy = std::cos(yaw / 2), sy = std::sin(yaw / 2);
  return Eigen::Quaterniond(cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                            cr * cp * sy - sr * sp * cy);
}

Measurement measurement_from(const EskfSample& pva, double course_min_speed) {
  Measurement z;
  z.stamp = pva.t;
  z.x = pva.position.x();
  z.y = pva.position.y();
  const double vx = pva.velocity.x(), vy = pva.velocity.y();
  z.speed = std::hypot(vx, vy);
  quaternion_to_rpy(pva.orientation, &z.roll, &z.pitch, &z.heading);
  z.has_course = z.speed >= course_min_speed;
  if (z.has_course) z.course = std::atan2(vy, vx);
  // psi_dot = (sin(roll) w_y + cos(roll) w_z) / cos(pitch) for ZYX angles.
  const Eigen::Vector3d& w = pva.angular_velocity;
  z.yaw_rate = (std::sin(z.roll) * w.y() + std::cos(z.roll) * w.z()) / std::cos(z.pitch);
  z.has_yaw_rate = true;
  // (x, y, v, psi) = J (position, velocity, attitude) to first order.
  Eigen::Matrix<double, 9, 9> P;
  for (int i = 0; i < 81; ++i) P(i / 9, i % 9) = pva.covariance[static_cast<size_t>(i)];
  const Eigen::Vector2d u = z.speed > 1e-6 ? Eigen::Vector2d(vx / z.speed, vy / z.speed)
                                           : Eigen::Vector2d(std::cos(z.heading), std::sin(z.heading));
  Eigen::Matrix<double, 4, 9> J = Eigen::Matrix<double, 4, 9>::Zero();
  J(0, 0) = J(1, 1) = 1.0;
  J(2, 3) = u.x();
  J(2, 4) = u.y();
  J(3, 8) = 1.0;
  z.covariance = J * (0.5 * (P + P.transpose())) * J.transpose();
  return z;
}

ControlEkf::ControlEkf(TruckModel model, ControlEkfConfig config) : model_(std::move(model)), config_(config) {}

bool ControlEkf::on_command(const CommandSample& command) {
  const TimeNs t = command.t;
  if (!finite({command.steering_command, command.acceleration_command}) ||
      (have_command_ && t <= last_command_stamp_)) {
    ++counters_.commands_rejected;
    return false;
  }
  const TimeNs acts = t + static_cast<TimeNs>(std::llround(model_.command_delay_s * 1e9));
  commands_.push_back({acts, {command.steering_command, command.acceleration_command}});
  last_command_stamp_ = t;
  have_command_ = true;
  ++counters_.commands;
  return true;
}

bool ControlEkf::on_eskf(const EskfSample& pva) {
  const Measurement z = measurement_from(pva, config_.course_min_speed_mps);
  const Eigen::Quaterniond& q = pva.orientation;
  if (!finite({z.x, z.y, z.speed, z.heading, pva.position.z(), q.x(), q.y(), q.z(), q.w(),
               pva.angular_velocity.z()}) ||
      (initialized_ && z.stamp <= t_)) {
    ++counters_.measurements_rejected;
    return false;
  }
  roll_ = z.roll;
  pitch_ = z.pitch;
  z_ = pva.position.z();
  // The ESKF reaching OK for the first time since this filter started (its start from GNSS
  // confirmed by LiDAR fixes) moves its state by up to metres and degrees: start over from it
  // rather than converge slowly through the truck model. Later returns to OK (a covariance that
  // grew over a stretch without structure and shrank again) are tracked, not reset.
  const bool eskf_recovered = initialized_ && !eskf_ok_since_start_ && pva.status == msg::STATUS_OK;
  eskf_status_ = pva.status;
  eskf_covariance_ = z.covariance;
  frame_id_ = pva.frame_id;
  ++counters_.measurements;
  const bool ok = eskf_status_ == msg::STATUS_OK;
  if (!initialized_) {
    initialize(z, z.yaw_rate, 0.0);
    eskf_ok_since_start_ = ok;
    return true;
  }
  predict_to(z.stamp);
  if (eskf_recovered || std::hypot(z.x - x_[kX], z.y - x_[kY]) > config_.reset_distance_m) {
    // The yaw rate from the ESKF as at the first start: the model's own, integrated through the
    // ESKF's unconfirmed start, was 0.19 rad/s off on urban_9 and turned the heading by 0.44 deg
    // within 20 ms of the reset, with status OK.
    ++counters_.resets;
    initialize(z, z.yaw_rate, x_[kA]);
    eskf_ok_since_start_ = ok;
    return true;
  }
  update(z);
  eskf_ok_since_start_ = eskf_ok_since_start_ || ok;
  return true;
}

void ControlEkf::predict_to(TimeNs t) {
  // The command in force at time tau is the latest one stamped at or before tau (zero-order hold,
  // as the VCU applies it); before the first command the inputs are zero.
  while (t_ < t) {
    while (commands_.size() >= 2 && commands_[1].stamp <= t_) commands_.pop_front();
    Inputs u;
    TimeNs end = t;
    if (!commands_.empty()) {
      if (commands_[0].stamp <= t_) {
        u = commands_[0].u;
        if (commands_.size() >= 2) end = std::min(end, commands_[1].stamp);
      } else {
        end = std::min(end, commands_[0].stamp);
      }
    }
    const double span = static_cast<double>(end - t_) * 1e-9;
    const int steps = std::max(1, static_cast<int>(std::ceil(span / config_.max_step_s - 1e-9)));
    for (int k = 0; k < steps; ++k) predict(span / steps, u);
    t_ = end;
  }
}

void ControlEkf::initialize(const Measurement& z, double yaw_rate, double acceleration) {
  const double beta = z.has_course ? wrap_angle(z.course - z.heading) : 0.0;
  x_ << z.x, z.y, z.speed, wrap_angle(z.heading), yaw_rate, acceleration, beta;
  P_.setZero();
  P_(kBeta, kBeta) = z.has_course ? 2.0 * config_.course_sigma_rad * config_.course_sigma_rad
                                  : config_.initial_sideslip_sigma * config_.initial_sideslip_sigma;
  P_(kX, kX) = P_(kY, kY) = config_.position_sigma_m * config_.position_sigma_m;
  P_(kV, kV) = config_.speed_sigma_mps * config_.speed_sigma_mps;
  P_(kPsi, kPsi) = config_.heading_sigma_rad * config_.heading_sigma_rad;
  P_(kR, kR) = config_.initial_yaw_rate_sigma * config_.initial_yaw_rate_sigma;
  P_(kA, kA) = config_.initial_acceleration_sigma * config_.initial_acceleration_sigma;
  t_ = z.stamp;
  initialized_ = true;
}

State propagate(const TruckModel& model, const State& x, const Inputs& u, double dt, Covariance* F,
                InputJacobian* G) {
  const double v = x[kV], psi = x[kPsi], r = x[kR], a = x[kA];
  const TermInputs in{v, r, a, u.steer, u.a_cmd};
  TermGradient gr, ga;
  const double r_dot = model.yaw_rate.value(in, model.min_speed_mps, &gr);
  const double a_dot = model.acceleration.value(in, model.min_speed_mps, &ga);
  const double c = std::cos(psi + x[kBeta]), s = std::sin(psi + x[kBeta]);
  State next = x;
  next[kX] += v * c * dt;
  next[kY] += v * s * dt;
  next[kV] += a * dt;
  next[kPsi] = wrap_angle(psi + r * dt);
  next[kR] += r_dot * dt;
  next[kA] += a_dot * dt;
  if (F) {
    // F = I + A dt, A the continuous Jacobian at x.
    F->setIdentity();
    (*F)(kX, kV) = c * dt;
    (*F)(kX, kPsi) = (*F)(kX, kBeta) = -v * s * dt;
    (*F)(kY, kV) = s * dt;
    (*F)(kY, kPsi) = (*F)(kY, kBeta) = v * c * dt;
    (*F)(kV, kA) = dt;
    (*F)(kPsi, kR) = dt;
    (*F)(kR, kV) = gr.v * dt;
    (*F)(kR, kR) += gr.r * dt;
    (*F)(kR, kA) = gr.a * dt;
    (*F)(kA, kV) = ga.v * dt;
    (*F)(kA, kR) = ga.r * dt;
    (*F)(kA, kA) += ga.a * dt;
  }
  if (G) {
    G->setZero();
    (*G)(kR, 0) = gr.steer * dt;
    (*G)(kR, 1) = gr.a_cmd * dt;
    (*G)(kA, 0) = ga.steer * dt;
    (*G)(kA, 1) = ga.a_cmd * dt;
  }
  return next;
}

void ControlEkf::predict(double dt, const Inputs& u) {
  Covariance F;
  InputJacobian G;
  x_ = propagate(model_, x_, u, dt, &F, &G);
  // Q = (B Qu B^T + Qs) dt with B = G / dt the continuous input Jacobian: the inputs' white noise
  // through the model, plus the small state noise.
  const Eigen::Matrix2d qu = Eigen::Vector2d(config_.steering_noise * config_.steering_noise,
                                             config_.acceleration_noise * config_.acceleration_noise)
                                 .asDiagonal();
  Covariance Q = (G * qu * G.transpose()) / dt;
  Q(kX, kX) += config_.position_noise * config_.position_noise * dt;
  Q(kY, kY) += config_.position_noise * config_.position_noise * dt;
  Q(kV, kV) += config_.speed_noise * config_.speed_noise * dt;
  Q(kPsi, kPsi) += config_.heading_noise * config_.heading_noise * dt;
  Q(kR, kR) += config_.yaw_rate_noise * config_.yaw_rate_noise * dt;
  Q(kA, kA) += config_.acceleration_state_noise * config_.acceleration_state_noise * dt;
  Q(kBeta, kBeta) += config_.sideslip_noise * config_.sideslip_noise * dt;
  P_ = F * P_ * F.transpose() + Q;
}

void ControlEkf::update(const Measurement& z) {
  // One row per measured quantity: z_i measures state `row`, or psi + beta for the course.
  constexpr int kMax = 6;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMax, 1> innovation(kMax), variance(kMax);
  Eigen::Matrix<double, Eigen::Dynamic, kStates, 0, kMax, kStates> H = Eigen::MatrixXd::Zero(kMax, kStates);
  int n = 0;
  auto add = [&](double residual, double sigma, int row, int also = -1) {
    innovation[n] = residual;
    variance[n] = sigma * sigma;
    H(n, row) = 1.0;
    if (also >= 0) H(n, also) = 1.0;
    ++n;
  };
  add(z.x - x_[kX], config_.position_sigma_m, kX);
  add(z.y - x_[kY], config_.position_sigma_m, kY);
  add(z.speed - x_[kV], config_.speed_sigma_mps, kV);
  add(wrap_angle(z.heading - x_[kPsi]), config_.heading_sigma_rad, kPsi);
  if (z.has_yaw_rate && config_.yaw_rate_sigma_radps > 0.0) add(z.yaw_rate - x_[kR], config_.yaw_rate_sigma_radps, kR);
  if (z.has_course) add(wrap_angle(z.course - x_[kPsi] - x_[kBeta]), config_.course_sigma_rad, kPsi, kBeta);
  innovation.conservativeResize(n);
  variance.conservativeResize(n);
  H.conservativeResize(n, kStates);
  const Eigen::Matrix<double, kStates, Eigen::Dynamic, 0, kStates, kMax> PHt = P_ * H.transpose();
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMax, kMax> S = H * PHt;
  S.diagonal() += variance;
  const Eigen::Matrix<double, kStates, Eigen::Dynamic, 0, kStates, kMax> K = S.llt().solve(PHt.transpose()).transpose();
  x_ += K * innovation;
  x_[kPsi] = wrap_angle(x_[kPsi]);
  x_[kBeta] = wrap_angle(x_[kBeta]);
  // Joseph form keeps P symmetric and positive definite.
  const Covariance IKH = Covariance::Identity() - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * variance.asDiagonal() * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
}

OutputCovariance ControlEkf::published_covariance() const {
  OutputCovariance C = config_.deviation_covariance_scale * P_.topLeftCorner<6, 6>();
  C.topLeftCorner<4, 4>() += eskf_covariance_;
  return C;
}

bool ControlEkf::output(ControlOutput* out) const {
  if (!initialized_) return false;
  ControlOutput& o = *out;
  o.t = t_;
  o.frame_id = frame_id_;
  o.seq = counters_.measurements - 1;
  o.position = Eigen::Vector3d(x_[kX], x_[kY], z_);
  o.orientation = rpy_to_quaternion(roll_, pitch_, x_[kPsi]);
  o.speed = x_[kV];
  o.heading = x_[kPsi];
  o.yaw_rate = x_[kR];
  o.acceleration = x_[kA];
  o.covariance = published_covariance();
  const bool stale = !have_command_ || static_cast<double>(t_ - last_command_stamp_) * 1e-9 > config_.command_timeout_s;
  o.status = eskf_status_;
  o.reason = msg::REASON_NONE;
  if (stale && o.status == msg::STATUS_OK) {
    o.status = msg::STATUS_DEGRADED;
    o.reason = msg::REASON_MEASUREMENT_TIMEOUT;
  }
  return true;
}

}  // namespace milepost::control_ekf
