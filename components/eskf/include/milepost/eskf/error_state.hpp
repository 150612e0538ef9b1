#pragma once
// The error-state Kalman filter's mathematics, free of messages and time bookkeeping
// (Sola, "Quaternion kinematics for the error-state Kalman filter", 2017, section 5, with the
// attitude error on the right: R_true = R Exp(dtheta)).
//
// Nominal state: p, v (world, UTM ENU), R (body to world), gyro bias bg, accelerometer bias ba,
// z, the part of the LiDAR pose's along-road error that persists from scan to scan, and k, the
// scale of the measured wheel speed (measured = k x the body's forward velocity).
// Error state (17): dp, dv, dtheta, dbg, dba, dz, dk, in that order. A state switched off keeps
// zero variance and zero correlations, so it is never corrected: with both biases, z and k off the
// filter is exactly the 9-state filter of the paper.
//
// Why z: successive scans see the same road, so the localizer's errors along it are correlated
// over about two seconds (autocorrelation 0.2-0.6 at lags of 0.1-1 s on every category's clips).
// Taken as independent, ten poses a second average that error away in the velocity and the
// accelerometer bias, which then carry it through a stretch without LiDAR information. z is a
// first-order Gauss-Markov process of unit variance (time constant tau), and a pose whose
// along-road variance is v (along its heading u, split_persistent) measures
// p_m = p + [sqrt(f v) u z; 0] + white noise (f the persistent share): each pose's persistent
// error is z in units of its own spread, so
// a flat pose (metres) and a sharp one (centimetres) share z without one's scale leaking into the
// other. Across the road z is left out: there the INS drifts with its heading error, and an offset
// state free to absorb lateral innovations lets the filter lag the LiDAR by its spread.
#include <Eigen/Core>

#include "milepost/eskf/so3.hpp"

namespace milepost::eskf {

constexpr int kErrorDim = 17;
constexpr int kP = 0, kV = 3, kTheta = 6, kBg = 9, kBa = 12, kZ = 15, kK = 16;

using ErrorCovariance = Eigen::Matrix<double, kErrorDim, kErrorDim>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

struct NominalState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();
  double z = 0.0;  // LiDAR persistent along-road error, in units of the pose's spread
  double k = 1.0;  // wheel-speed scale: measured speed / forward velocity
};

struct ProcessNoise {
  double gyro_noise_density = 0.0;   // rad/s/sqrt(Hz)
  double accel_noise_density = 0.0;  // m/s^2/sqrt(Hz)
  double gyro_bias_walk = 0.0;       // rad/s/sqrt(s); 0 with the bias off
  double accel_bias_walk = 0.0;
  double gravity = 9.80665;
  double lidar_correlation_time_s = 0.0;  // tau of z; 0: z off
  double speed_scale_walk = 0.0;          // random walk of k, 1/sqrt(s); 0 with the speed off
};

// One strapdown step over dt with the body rate `gyro` and specific force `accel` (raw, the
// bias is removed here):
//   p += v dt + 1/2 (R a + g) dt^2,  v += (R a + g) dt,  R = R Exp(w dt),  z *= rho,
// and P = F P F^T + Q with F the Jacobian of exactly that step (the 1/2 dt^2 terms included);
// rho = exp(-dt / tau) (0 with z off) and z's noise 1 - rho^2.
void propagate(NominalState& x, ErrorCovariance& P, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
               double dt, const ProcessNoise& q);
// The nominal step alone (what propagate() does to x).
void propagate_nominal(NominalState& x, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, double dt,
                       double gravity, double correlation_time_s = 0.0);
// F of that step at the state before it: dx' = F dx to first order.
ErrorCovariance transition_jacobian(const NominalState& x, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
                                    double dt, double correlation_time_s = 0.0);
// exp(-dt / tau), 0 for tau <= 0.
double correlation_decay(double dt, double correlation_time_s);

struct PoseUpdateResult {
  bool accepted = false;
  double nis = 0.0;   // normalized innovation squared, y^T S^-1 y (6 dof)
  Vector6d innovation = Vector6d::Zero();  // position (world), attitude (-Log(R_m^T R))
};

// Update from a measured pose (p_m, R_m) with covariance `cov` over [dp (world), dtheta (right
// perturbation at R_m)]. Residual y = [p_m - p; -theta], theta = Log(R_m^T R); Jacobian
// H = [I 0 0 0 0 0; 0 0 Jr^-1(theta) 0 0 0]. With a persistent-error scale a (world x/y) the
// pose also measures z: y = [p_m - p - [a z; 0]; -theta] and H's position rows gain [a; 0] at dz,
// `cov` then being the white part alone (a = 0: the plain update). When gate_nis > 0 an
// innovation with NIS above it is rejected and the state is left untouched. Joseph-form
// covariance update, then the ESKF reset Jacobian G = I - [dtheta/2]x on the attitude block.
PoseUpdateResult update_pose(NominalState& x, ErrorCovariance& P, const Eigen::Vector3d& p_m,
                             const Eigen::Matrix3d& R_m, const Matrix6d& cov, double gate_nis,
                             const Eigen::Vector2d& persistent_scale = Eigen::Vector2d::Zero());

// A pose's covariance C (6x6, [dp world, dtheta]) split into the persistent share `fraction` of
// its along-heading variance and the white rest. Along the heading u (R's x axis, horizontal) C
// holds v = 1 / (w^T C^-1 w), w = [u; 0], the variance left along u when every other axis is known
// (C's own lon axis if nothing correlates with it). Returns a = sqrt(fraction v) u, the scale of
// update_pose, and sets `white` (if given) to C - fraction v w w^T, positive semi-definite for
// fraction <= 1 (v from the horizontal block alone would not be: the yaw correlates with the
// position). a = 0 and `white` = C when C gives no v.
Eigen::Vector2d split_persistent(const Matrix6d& cov, const Eigen::Matrix3d& R, double fraction, Matrix6d* white);

// The velocity along the body's z axis measured as zero with standard deviation `sigma` (the
// truck stays on the road): y = 0 - e_z^T R^T v, H = [0, e_z^T R^T, e_z^T [R^T v]x, 0, 0, 0, 0]
// (R_true^T = (I - [dtheta]x) R^T). Joseph form and the reset, as update_pose. Returns the
// innovation.
double update_body_vertical_velocity(NominalState& x, ErrorCovariance& P, double sigma);

// A wheel speed `measured` (m/s, standard deviation `sigma`) as k times the forward velocity:
// y = measured - k e_x^T R^T v, H = [0, k e_x^T R^T, k e_x^T [R^T v]x, 0, 0, 0, e_x^T R^T v].
// Returns the innovation.
double update_speed(NominalState& x, ErrorCovariance& P, double measured, double sigma);

}  // namespace milepost::eskf
