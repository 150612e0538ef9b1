// The filter's mathematics: SO(3) maps and Jacobians, the transition Jacobian against numeric
// differentiation, the pose update and the chi-square gate.
#include <gtest/gtest.h>

#include <random>

#include "milepost/eskf/error_state.hpp"
#include "milepost/common/chi_square.hpp"

namespace milepost::eskf {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

Vector3d random_vector(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  const double x = u(rng), y = u(rng), z = u(rng);
  return {x, y, z};
}

TEST(So3, ExpAndLogAreInverseAtSmallAndLargeAngles) {
  std::mt19937_64 rng(1);
  for (double scale : {1e-9, 1e-4, 0.3, 1.5, 3.0}) {
    for (int i = 0; i < 50; ++i) {
      Vector3d theta = random_vector(rng, scale);
      if (theta.norm() > 3.1) theta *= 3.1 / theta.norm();
      EXPECT_LT((so3::log(so3::exp(theta)) - theta).norm(), 1e-9 * std::max(1.0, theta.norm())) << theta.transpose();
      const Matrix3d R = so3::exp(theta);
      EXPECT_LT((R.transpose() * R - Matrix3d::Identity()).norm(), 1e-12);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    }
  }
}

TEST(So3, RightJacobianMatchesItsDefinitionAndItsInverse) {
  std::mt19937_64 rng(2);
  for (double scale : {1e-7, 0.1, 1.0, 2.5}) {
    for (int i = 0; i < 20; ++i) {
      Vector3d theta = random_vector(rng, scale);
      if (theta.norm() > 3.0) theta *= 3.0 / theta.norm();  // Log's range ends at pi
      const Vector3d d = random_vector(rng, 1e-6);
      // Exp(theta + d) = Exp(theta) Exp(Jr d) + O(d^2)
      const Vector3d lhs = so3::log(so3::exp(theta).transpose() * so3::exp(theta + d));
      EXPECT_LT((lhs - so3::right_jacobian(theta) * d).norm(), 1e-11);
      // Log(Exp(theta) Exp(d)) = theta + Jr^-1 d + O(d^2)
      EXPECT_LT((so3::log(so3::exp(theta) * so3::exp(d)) - theta - so3::right_jacobian_inverse(theta) * d).norm(), 1e-11);
      EXPECT_LT((so3::right_jacobian(theta) * so3::right_jacobian_inverse(theta) - Matrix3d::Identity()).norm(), 1e-9);
    }
  }
}

// The error of x_b against x_a as the filter defines it (right attitude error).
Eigen::Matrix<double, kErrorDim, 1> difference(const NominalState& b, const NominalState& a) {
  Eigen::Matrix<double, kErrorDim, 1> e;
  e.segment<3>(kP) = b.p - a.p;
  e.segment<3>(kV) = b.v - a.v;
  e.segment<3>(kTheta) = so3::log(a.R.transpose() * b.R);
  e.segment<3>(kBg) = b.bg - a.bg;
  e.segment<3>(kBa) = b.ba - a.ba;
  e(kZ) = b.z - a.z;
  e(kK) = b.k - a.k;
  return e;
}

NominalState perturbed(const NominalState& x, const Eigen::Matrix<double, kErrorDim, 1>& d) {
  NominalState y = x;
  y.p += d.segment<3>(kP);
  y.v += d.segment<3>(kV);
  y.R = x.R * so3::exp(d.segment<3>(kTheta));
  y.bg += d.segment<3>(kBg);
  y.ba += d.segment<3>(kBa);
  y.z += d(kZ);
  y.k += d(kK);
  return y;
}

TEST(ErrorState, TransitionJacobianMatchesNumericDifferentiation) {
  std::mt19937_64 rng(3);
  NominalState x;
  // F does not depend on p; a small p keeps the numeric difference free of UTM-scale rounding.
  x.p = Vector3d(10.0, 20.0, 5.0);
  x.v = Vector3d(20.0, 15.0, 0.5);
  x.R = so3::exp(Vector3d(0.02, -0.03, 0.9));
  x.bg = Vector3d(1e-3, -2e-3, 5e-4);
  x.ba = Vector3d(0.05, -0.02, 0.03);
  const Vector3d gyro(0.01, -0.02, 0.3), accel(0.8, 1.2, 9.9);
  x.z = 0.7;
  const double dt = 0.01, tau = 2.0;  // tau: the LiDAR's persistent error decays as exp(-dt / tau)
  const ErrorCovariance F = transition_jacobian(x, gyro, accel, dt, tau);
  NominalState x1 = x;
  propagate_nominal(x1, gyro, accel, dt, 9.80665, tau);
  const double h = 1e-6;
  for (int i = 0; i < kErrorDim; ++i) {
    Eigen::Matrix<double, kErrorDim, 1> d = Eigen::Matrix<double, kErrorDim, 1>::Zero();
    d(i) = h;
    NominalState y = perturbed(x, d);
    propagate_nominal(y, gyro, accel, dt, 9.80665, tau);
    const Eigen::Matrix<double, kErrorDim, 1> numeric = difference(y, x1) / h;
    EXPECT_LT((numeric - F.col(i)).norm(), 2e-6) << "column " << i << "\nnumeric " << numeric.transpose()
                                                 << "\nanalytic " << F.col(i).transpose();
  }
}

TEST(ErrorState, PoseUpdateMovesTowardTheMeasurementByTheKalmanWeights) {
  NominalState x;
  x.p = Vector3d(100.0, 200.0, 10.0);
  x.R = so3::exp(Vector3d(0.0, 0.0, 1.0));
  ErrorCovariance P = ErrorCovariance::Identity() * 1e-2;
  const Vector3d p_m = x.p + Vector3d(0.1, -0.2, 0.05);
  const Vector3d dtheta(0.001, -0.002, 0.01);
  const Matrix3d R_m = x.R * so3::exp(dtheta);
  // Equal prior and measurement variance: the update lands half-way.
  const Matrix6d cov = Matrix6d::Identity() * 1e-2;
  const NominalState before = x;
  const PoseUpdateResult r = update_pose(x, P, p_m, R_m, cov, 0.0);
  ASSERT_TRUE(r.accepted);
  EXPECT_LT((x.p - (before.p + 0.5 * (p_m - before.p))).norm(), 1e-9);
  EXPECT_LT((so3::log(before.R.transpose() * x.R) - 0.5 * dtheta).norm(), 2e-5);
  EXPECT_NEAR(P(0, 0), 0.5e-2, 1e-9);
  EXPECT_LT(P(kTheta + 2, kTheta + 2), 0.51e-2);
  // The NIS of this innovation: y^T S^-1 y with S = 2e-2 I (to first order in the Jacobian).
  const double expected = ((p_m - before.p).squaredNorm() + dtheta.squaredNorm()) / 2e-2;
  EXPECT_NEAR(r.nis, expected, 1e-3 * expected);
}

TEST(ErrorState, GateRejectsALargeInnovationAndLeavesTheStateAlone) {
  NominalState x;
  ErrorCovariance P = ErrorCovariance::Identity() * 1e-4;
  const Matrix6d cov = Matrix6d::Identity() * 1e-4;
  const NominalState before = x;
  const ErrorCovariance P_before = P;
  const PoseUpdateResult r = update_pose(x, P, Vector3d(5.0, 0.0, 0.0), Matrix3d::Identity(), cov,
                                         chi_square_quantile(0.9999, 6));
  EXPECT_FALSE(r.accepted);
  EXPECT_GT(r.nis, 1e4);
  EXPECT_EQ(x.p, before.p);
  EXPECT_EQ(P, P_before);
}

// The road constraint: the velocity along the body's z, h = e_z^T R^T v. With variance on the
// velocity (or the attitude) alone, the update moves that part of the state along h's gradient
// (numeric, through R Exp(dtheta)), toward h = 0, by the scalar Kalman weight.
TEST(ErrorState, ZeroVerticalVelocityMovesAlongTheGradientTowardZero) {
  const Matrix3d R = so3::exp(Vector3d(0.02, -0.03, 1.1));
  const Vector3d v(12.0, 20.0, 0.8);
  auto h = [](const Matrix3d& r, const Vector3d& vel) { return (r.transpose() * vel).z(); };
  const double sigma = 0.1;
  for (int part : {kV, kTheta}) {
    NominalState x;
    x.R = R;
    x.v = v;
    ErrorCovariance P = ErrorCovariance::Zero();
    const double var = part == kV ? 0.04 : 1e-4;
    P.block<3, 3>(part, part) = Matrix3d::Identity() * var;
    Vector3d g;
    for (int i = 0; i < 3; ++i) {
      Vector3d d = Vector3d::Zero();
      d(i) = 1e-7;
      g(i) = part == kV ? (h(R, v + d) - h(R, v - d)) / 2e-7 : (h(R * so3::exp(d), v) - h(R * so3::exp(-d), v)) / 2e-7;
    }
    const double h0 = h(R, v);
    const double y = update_body_vertical_velocity(x, P, sigma);
    EXPECT_DOUBLE_EQ(y, -h0);
    const Vector3d moved = part == kV ? Vector3d(x.v - v) : so3::log(R.transpose() * x.R);
    // dx = P H^T y / (H P H^T + sigma^2), H the gradient.
    const Vector3d expected = var * g * (-h0) / (var * g.squaredNorm() + sigma * sigma);
    EXPECT_LT((moved - expected).norm(), 1e-6 * expected.norm()) << "part " << part;
    EXPECT_LT(std::abs(h(x.R, x.v)), std::abs(h0));
    const double left = P.block<3, 3>(part, part).trace();
    EXPECT_LT(left, 3.0 * var);  // it learned something
  }
}

// The wheel speed: h = k e_x^T R^T v. With variance on the velocity, the attitude or k alone, the
// update moves that part along h's numeric gradient, toward the measured speed, by the scalar
// Kalman weight.
TEST(ErrorState, SpeedUpdateMovesAlongTheGradientTowardTheMeasuredSpeed) {
  const Matrix3d R = so3::exp(Vector3d(0.02, -0.03, 1.1));
  const Vector3d v(12.0, 20.0, 0.8);
  const double k = 1.004, measured = 23.5, sigma = 0.05;
  auto h = [](const Matrix3d& r, const Vector3d& vel, double scale) { return scale * (r.transpose() * vel).x(); };
  for (int part : {kV, kTheta, kK}) {
    NominalState x;
    x.R = R;
    x.v = v;
    x.k = k;
    ErrorCovariance P = ErrorCovariance::Zero();
    const int n = part == kK ? 1 : 3;
    const double var = part == kV ? 0.04 : part == kTheta ? 1e-4 : 1e-4;
    P.block(part, part, n, n) = Eigen::MatrixXd::Identity(n, n) * var;
    Eigen::VectorXd g(n);
    for (int i = 0; i < n; ++i) {
      Vector3d d = Vector3d::Zero();
      d(i) = 1e-7;
      if (part == kV) g(i) = (h(R, v + d, k) - h(R, v - d, k)) / 2e-7;
      if (part == kTheta) g(i) = (h(R * so3::exp(d), v, k) - h(R * so3::exp(-d), v, k)) / 2e-7;
      if (part == kK) g(i) = (h(R, v, k + 1e-7) - h(R, v, k - 1e-7)) / 2e-7;
    }
    const double y0 = measured - h(R, v, k);
    EXPECT_DOUBLE_EQ(update_speed(x, P, measured, sigma), y0);
    Eigen::VectorXd moved(n);
    if (part == kV) moved = x.v - v;
    if (part == kTheta) moved = so3::log(R.transpose() * x.R);
    if (part == kK) moved(0) = x.k - k;
    const Eigen::VectorXd expected = var * g * y0 / (var * g.squaredNorm() + sigma * sigma);
    EXPECT_LT((moved - expected).norm(), 1e-6 * expected.norm()) << "part " << part;
    EXPECT_LT(std::abs(measured - h(x.R, x.v, x.k)), std::abs(y0));
  }
}

TEST(ChiSquare, QuantilesMatchTheTables) {
  EXPECT_NEAR(chi_square_quantile(0.95, 1), 3.841459, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.99, 6), 16.811894, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.9999, 6), 27.856258, 1e-4);
  EXPECT_NEAR(chi_square_quantile(0.5, 9), 8.342833, 1e-5);
  EXPECT_NEAR(chi_square_cdf(12.591587, 6), 0.95, 1e-7);
}

}  // namespace
}  // namespace milepost::eskf
