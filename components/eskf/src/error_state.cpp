#include "milepost/eskf/error_state.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>

namespace milepost::eskf {

using Eigen::Matrix3d;
using Eigen::Vector3d;

double correlation_decay(double dt, double correlation_time_s) {
  return correlation_time_s > 0.0 ? std::exp(-dt / correlation_time_s) : 0.0;
}

void propagate_nominal(NominalState& x, const Vector3d& gyro, const Vector3d& accel, double dt, double gravity,
                       double correlation_time_s) {
  const Vector3d w = gyro - x.bg;
  const Vector3d a = accel - x.ba;
  const Vector3d acc = x.R * a + Vector3d(0.0, 0.0, -gravity);
  x.p += x.v * dt + acc * (0.5 * dt * dt);
  x.v += acc * dt;
  // Re-orthonormalized every step so rounding never accumulates into a non-rotation.
  x.R = Eigen::Quaterniond(x.R * so3::exp(w * dt)).normalized().toRotationMatrix();
  x.z *= correlation_decay(dt, correlation_time_s);
}

ErrorCovariance transition_jacobian(const NominalState& x, const Vector3d& gyro, const Vector3d& accel, double dt,
                                    double correlation_time_s) {
  const Vector3d w = gyro - x.bg;
  const Vector3d a = accel - x.ba;
  const Matrix3d& R = x.R;
  const Matrix3d Ra_x = R * so3::skew(a);
  const double dt2 = 0.5 * dt * dt;
  ErrorCovariance F = ErrorCovariance::Identity();
  F.block<3, 3>(kP, kV) = Matrix3d::Identity() * dt;
  F.block<3, 3>(kP, kTheta) = -Ra_x * dt2;
  F.block<3, 3>(kP, kBa) = -R * dt2;
  F.block<3, 3>(kV, kTheta) = -Ra_x * dt;
  F.block<3, 3>(kV, kBa) = -R * dt;
  F.block<3, 3>(kTheta, kTheta) = so3::exp(w * dt).transpose();
  F.block<3, 3>(kTheta, kBg) = -so3::right_jacobian(w * dt) * dt;
  F(kZ, kZ) = correlation_decay(dt, correlation_time_s);
  return F;
}

void propagate(NominalState& x, ErrorCovariance& P, const Vector3d& gyro, const Vector3d& accel, double dt,
               const ProcessNoise& q) {
  // The dense F P F^T is the form that is easy to check against the numeric Jacobian; at 16
  // states it costs a few microseconds.
  const double rho = correlation_decay(dt, q.lidar_correlation_time_s);
  const ErrorCovariance F = transition_jacobian(x, gyro, accel, dt, q.lidar_correlation_time_s);
  propagate_nominal(x, gyro, accel, dt, q.gravity, q.lidar_correlation_time_s);
  ErrorCovariance next = F * P * F.transpose();
  const double qv = q.accel_noise_density * q.accel_noise_density * dt;
  const double qt = q.gyro_noise_density * q.gyro_noise_density * dt;
  const double qbg = q.gyro_bias_walk * q.gyro_bias_walk * dt;
  const double qba = q.accel_bias_walk * q.accel_bias_walk * dt;
  for (int i = 0; i < 3; ++i) {
    // Velocity noise also reaches position within the step (integrated white acceleration).
    next(kP + i, kP + i) += qv * dt * dt / 3.0;
    next(kP + i, kV + i) += qv * dt / 2.0;
    next(kV + i, kP + i) += qv * dt / 2.0;
    next(kV + i, kV + i) += qv;
    next(kTheta + i, kTheta + i) += qt;
    next(kBg + i, kBg + i) += qbg;
    next(kBa + i, kBa + i) += qba;
  }
  if (q.lidar_correlation_time_s > 0.0) next(kZ, kZ) += 1.0 - rho * rho;
  next(kK, kK) += q.speed_scale_walk * q.speed_scale_walk * dt;
  P = 0.5 * (next + next.transpose());
}

namespace {

// The error state dx into the nominal state, and P = G next G^T with the reset Jacobian
// G = I - [dtheta/2]x on the attitude block (`next` the updated covariance before the reset).
void inject(NominalState& x, ErrorCovariance& P, const Eigen::Matrix<double, kErrorDim, 1>& dx, const ErrorCovariance& next) {
  x.p += dx.segment<3>(kP);
  x.v += dx.segment<3>(kV);
  const Vector3d dtheta = dx.segment<3>(kTheta);
  x.R = Eigen::Quaterniond(x.R * so3::exp(dtheta)).normalized().toRotationMatrix();
  x.bg += dx.segment<3>(kBg);
  x.ba += dx.segment<3>(kBa);
  x.z += dx(kZ);
  x.k += dx(kK);
  ErrorCovariance G = ErrorCovariance::Identity();
  G.block<3, 3>(kTheta, kTheta) -= so3::skew(0.5 * dtheta);
  const ErrorCovariance reset = G * next * G.transpose();
  P = 0.5 * (reset + reset.transpose());
}

}  // namespace

PoseUpdateResult update_pose(NominalState& x, ErrorCovariance& P, const Vector3d& p_m, const Matrix3d& R_m,
                             const Matrix6d& cov, double gate_nis, const Eigen::Vector2d& persistent_scale) {
  PoseUpdateResult out;
  const Vector3d theta = so3::log(R_m.transpose() * x.R);
  out.innovation.head<3>() = p_m - x.p;
  out.innovation.tail<3>() = -theta;

  Eigen::Matrix<double, 6, kErrorDim> H = Eigen::Matrix<double, 6, kErrorDim>::Zero();
  H.block<3, 3>(0, kP) = Matrix3d::Identity();
  H.block<3, 3>(3, kTheta) = so3::right_jacobian_inverse(theta);
  if (!persistent_scale.isZero()) {
    out.innovation.head<2>() -= persistent_scale * x.z;
    H.block<2, 1>(0, kZ) = persistent_scale;
  }

  // The attitude noise enters the residual as -n (R_m^T R_true = Exp(-n)): its correlation with
  // the position noise changes sign.
  Matrix6d noise = cov;
  noise.block<3, 3>(0, 3) = -cov.block<3, 3>(0, 3);
  noise.block<3, 3>(3, 0) = -cov.block<3, 3>(3, 0);

  const Eigen::Matrix<double, kErrorDim, 6> PHt = P * H.transpose();
  const Matrix6d S = H * PHt + noise;
  const Eigen::LDLT<Matrix6d> ldlt(S);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) {
    out.nis = std::numeric_limits<double>::infinity();
    return out;
  }
  out.nis = out.innovation.dot(ldlt.solve(out.innovation));
  if (!std::isfinite(out.nis) || (gate_nis > 0.0 && out.nis > gate_nis)) return out;

  const Eigen::Matrix<double, kErrorDim, 6> K = ldlt.solve(PHt.transpose()).transpose();
  const Eigen::Matrix<double, kErrorDim, 1> dx = K * out.innovation;
  ErrorCovariance IKH = ErrorCovariance::Identity() - K * H;
  const ErrorCovariance next = IKH * P * IKH.transpose() + K * noise * K.transpose();

  inject(x, P, dx, next);
  out.accepted = true;
  return out;
}

Eigen::Vector2d split_persistent(const Matrix6d& cov, const Matrix3d& R, double fraction, Matrix6d* white) {
  if (white) *white = cov;
  Vector6d w = Vector6d::Zero();
  w.head<2>() = R.col(0).head<2>().normalized();
  const double info = w.dot(cov.ldlt().solve(w));
  if (!std::isfinite(info) || !(info > 0.0)) return Eigen::Vector2d::Zero();
  const double persistent = fraction / info;
  if (white) *white -= persistent * w * w.transpose();
  return std::sqrt(persistent) * w.head<2>();
}

namespace {

// One scalar measurement with innovation y, Jacobian H and noise variance `noise` (Joseph form).
void update_scalar(NominalState& x, ErrorCovariance& P, const Eigen::Matrix<double, 1, kErrorDim>& H, double y,
                   double noise) {
  const Eigen::Matrix<double, kErrorDim, 1> PHt = P * H.transpose();
  const double S = H.dot(PHt) + noise;
  if (!(S > 0.0) || !std::isfinite(S)) return;
  const Eigen::Matrix<double, kErrorDim, 1> K = PHt / S;
  const Eigen::Matrix<double, kErrorDim, 1> dx = K * y;
  const ErrorCovariance IKH = ErrorCovariance::Identity() - K * H;
  const ErrorCovariance next = IKH * P * IKH.transpose() + noise * K * K.transpose();
  inject(x, P, dx, next);
}

}  // namespace

double update_body_vertical_velocity(NominalState& x, ErrorCovariance& P, double sigma) {
  const Vector3d u = x.R.transpose() * x.v;  // the velocity in the body frame
  Eigen::Matrix<double, 1, kErrorDim> H = Eigen::Matrix<double, 1, kErrorDim>::Zero();
  H.segment<3>(kV) = x.R.transpose().row(2);
  H.segment<3>(kTheta) = so3::skew(u).row(2);
  const double y = -u.z();
  update_scalar(x, P, H, y, sigma * sigma);
  return y;
}

double update_speed(NominalState& x, ErrorCovariance& P, double measured, double sigma) {
  const Vector3d u = x.R.transpose() * x.v;
  Eigen::Matrix<double, 1, kErrorDim> H = Eigen::Matrix<double, 1, kErrorDim>::Zero();
  H.segment<3>(kV) = x.k * x.R.transpose().row(0);
  H.segment<3>(kTheta) = x.k * so3::skew(u).row(0);
  H(kK) = u.x();
  const double y = measured - x.k * u.x();
  update_scalar(x, P, H, y, sigma * sigma);
  return y;
}

}  // namespace milepost::eskf
