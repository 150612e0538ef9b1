// The ESKF and the LiDAR pose's covariance: its scale and frame, errors along the road that
// persist from scan to scan, a yaw correlated with them, a wrong roll.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>

#include "eskf_test_drive.hpp"

namespace milepost::eskf {
namespace {

// Variance of the position along a horizontal direction after one update from a pose that is
// sure laterally (0.01 m) and unsure longitudinally (1 m), the shape of a highway match.
double variance_along(const std::string& frame, const Eigen::Vector2d& direction) {
  EskfConfig cfg;
  cfg.lidar.covariance_frame = frame;
  cfg.lidar.gating = false;
  cfg.lidar.covariance_scale = cfg.lidar.covariance_scale_lateral = cfg.lidar.covariance_scale_yaw = 1.0;
  Eskf f(cfg);
  NominalState x;
  x.p = Eigen::Vector3d(620000.0, 3460000.0, 150.0);
  x.R = so3::exp(Eigen::Vector3d(0.0, 0.0, 0.9));
  const ErrorCovariance P = ErrorCovariance::Identity();
  f.start(0, x, P, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 9.80665));
  f.on_imu(10'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 9.80665));
  msg::LidarPose pose;
  pose.header().stamp(to_msg_time(10'000'000));
  pose.pose().position().x(x.p.x());
  pose.pose().position().y(x.p.y());
  pose.pose().position().z(x.p.z());
  const Eigen::Quaterniond q(x.R);
  pose.pose().orientation().x(q.x());
  pose.pose().orientation().y(q.y());
  pose.pose().orientation().z(q.z());
  pose.pose().orientation().w(q.w());
  const double var[6] = {1.0, 1e-4, 0.01, 1e-6, 1e-6, 1e-6};
  for (int i = 0; i < 6; ++i) pose.covariance()[static_cast<size_t>(i * 7)] = var[i];
  EXPECT_TRUE(on_message(f, pose));
  EXPECT_EQ(f.counters().lidar_accepted, 1u);
  const Eigen::Vector2d d = direction.normalized();
  return d.dot(f.covariance().block<2, 2>(kP, kP) * d);
}

// lidar.covariance_scale multiplies the pose's covariance, correlations included: a pose taken
// with the scale 3 leaves the state and covariance of the same pose with its covariance tripled
// (a symmetrization that read entries it had already scaled once made the covariance asymmetric
// and the filter's covariance indefinite within a few updates).
TEST(Eskf, CovarianceScaleMultipliesThePosesCovarianceAsAWhole) {
  auto after_update = [](double scale, double factor) {
    EskfConfig cfg;
    cfg.lidar.gating = false;
    cfg.lidar.covariance_scale = scale;
    Eskf f(cfg);
    const NominalState x = testing::moving_state(0.9);
    f.start(0, x, ErrorCovariance::Identity() * 1e-3, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 9.80665));
    f.on_imu(10'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 9.80665));
    msg::LidarPose pose;
    pose.header().stamp(to_msg_time(10'000'000));
    pose.pose().position().x(x.p.x() + 0.05);
    pose.pose().position().y(x.p.y() - 0.02);
    pose.pose().position().z(x.p.z());
    const Eigen::Quaterniond q(x.R * so3::exp(Eigen::Vector3d(0.0, 0.0, 0.001)));
    pose.pose().orientation().x(q.x());
    pose.pose().orientation().y(q.y());
    pose.pose().orientation().z(q.z());
    pose.pose().orientation().w(q.w());
    // Body frame: lon 0.1 m, lat 0.01 m, yaw 0.02 deg, lon-lat and lat-yaw correlated.
    Matrix6d c = Matrix6d::Zero();
    c.diagonal() << 0.01, 1e-4, 1e-4, 1e-6, 1e-6, 1.2e-7;
    c(0, 1) = c(1, 0) = 0.6 * 0.1 * 0.01;
    c(1, 5) = c(5, 1) = -0.5 * 0.01 * std::sqrt(1.2e-7);
    for (int i = 0; i < 36; ++i) pose.covariance()[static_cast<size_t>(i)] = factor * c(i / 6, i % 6);
    EXPECT_TRUE(on_message(f, pose));
    return std::make_pair(f.state().p, f.covariance());
  };
  const auto [p_scaled, P_scaled] = after_update(3.0, 1.0);
  const auto [p_tripled, P_tripled] = after_update(1.0, 3.0);
  EXPECT_LT((p_scaled - p_tripled).norm(), 1e-9);
  EXPECT_LT((P_scaled - P_tripled).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<ErrorCovariance>(P_scaled).eigenvalues().minCoeff(), 0.0);
}

TEST(Eskf, PoseCovarianceIsReadInTheConfiguredFrame) {
  const double yaw = 0.9;
  const Eigen::Vector2d lateral(-std::sin(yaw), std::cos(yaw));
  // Body (the IDL's right perturbation): the sure axis is the truck's lateral one.
  EXPECT_LT(variance_along("body", lateral), 2e-4);
  EXPECT_GT(variance_along("body", Eigen::Vector2d(std::cos(yaw), std::sin(yaw))), 0.4);
  // World: the sure axis is UTM north.
  EXPECT_LT(variance_along("world", Eigen::Vector2d(0.0, 1.0)), 2e-4);
  EXPECT_GT(variance_along("world", lateral), 0.1);
}

}  // namespace
}  // namespace milepost::eskf

namespace milepost::eskf {
namespace {

using namespace milepost::eskf::testing;
using Eigen::Vector3d;

// Localizer errors along the road persist from scan to scan (autocorrelation 0.2-0.6 at lags up
// to 1 s on the simulated clips). Poses with such an error (5 cm, tau 2 s, on 2 cm white noise)
// for 30 s, then 10 s without LiDAR: the filter that models the persistence (the default) keeps
// a velocity and a covariance that the outage's along-road error stays within; the one that
// takes every pose as independent averages the error into its velocity and reports a position
// several times surer than it is.
TEST(Eskf, PersistentLidarErrorsAlongTheRoadLeaveTheDeadReckoningHonest) {
  const sim::ImuSpec imu;
  PoseNoise noise;
  noise.xy_std = 0.02;
  noise.along_persistent_std = 0.05;
  noise.along_persistent_time_s = 2.0;
  auto run_with = [&](double fraction, uint64_t seed, double* z2_track) {
    const sim::DriveLog log = drive(40.0, 25.0, seed);
    const Stream s = make_stream(log, imu, 100 + seed, 0.05, 0.1, 30.0, noise);
    EskfConfig c = config_for(imu);
    c.lidar.correlated_fraction = fraction;
    Eskf f(c);
    start_at_truth(f, log, s.imu.front());
    const TimeNs t0 = s.imu.front().t;
    double sum = 0.0;
    int n = 0;
    for (const Event& e : s.events) {
      if (e.is_imu && from_msg_time(e.imu.header().stamp()) == t0) continue;
      feed(f, e);
      const double t = to_seconds(f.time() - t0);
      if (!e.is_imu || t < 10.0 || t > 30.0) continue;
      // The velocity along the heading against its reported variance while tracking.
      const sim::TruthState truth = sim::interpolate(log.truth, f.time());
      const Eigen::Vector3d u = f.state().R.col(0);
      const double dv = u.dot(f.state().v - truth.orientation * truth.velocity_body);
      sum += dv * dv / u.dot(f.covariance().block<3, 3>(kV, kV) * u);
      ++n;
    }
    *z2_track = sum / n;
    const sim::TruthState truth = sim::interpolate(log.truth, f.time());
    const Eigen::Vector3d u = f.state().R.col(0);
    const double dp = u.dot(f.state().p - truth.position);
    return dp * dp / u.dot(f.covariance().block<3, 3>(kP, kP) * u);
  };
  double on_end = 0.0, off_end = 0.0, on_track = 0.0, off_track = 0.0;
  const int seeds = 8;
  for (uint64_t seed = 1; seed <= seeds; ++seed) {
    double track = 0.0;
    on_end += run_with(0.5, seed, &track) / seeds;
    on_track += track / seeds;
    off_end += run_with(0.0, seed, &track) / seeds;
    off_track += track / seeds;
  }
  std::printf("along-road velocity NEES while tracking: %.2f modelled, %.2f independent; position NEES after "
              "the 10 s outage: %.2f modelled, %.2f independent (1 when honest)\n",
              on_track, off_track, on_end, off_end);
  EXPECT_LT(on_track, 2.5);
  EXPECT_LT(on_end, 2.5);
  EXPECT_GT(off_track, 3.0 * on_track);
}

// The persistent share is split off along the heading from the variance left there when every
// other axis is known: a pose whose longitudinal error is correlated with its yaw (a diagonal
// ridge of the likelihood) keeps a positive white part, and the filter's covariance stays
// positive definite. Split off from the horizontal block alone, the white part of this pose is
// indefinite and the covariance lost its positivity within a few updates (a start on urban_2
// diverged by 500 m).
TEST(Eskf, APoseWhoseAlongRoadErrorCorrelatesWithItsYawKeepsTheCovariancePositive) {
  EskfConfig cfg;
  cfg.lidar.gating = false;
  Eskf f(cfg);
  const NominalState x = testing::moving_state(0.4);
  ErrorCovariance P = ErrorCovariance::Identity() * 0.01;
  f.start(0, x, P, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 9.80665));
  // Body frame: lon 0.3 m, lat 0.02 m, yaw 0.2 deg, lon-yaw correlation 0.98.
  Matrix6d body = Matrix6d::Zero();
  const double s_lon = 0.3, s_lat = 0.02, s_yaw = 0.2 * M_PI / 180.0, rho = 0.98;
  body.diagonal() << s_lon * s_lon, s_lat * s_lat, 0.01 * 0.01, 1e-6, 1e-6, s_yaw * s_yaw;
  body(0, 5) = body(5, 0) = rho * s_lon * s_yaw;
  Matrix6d T = Matrix6d::Identity();
  T.block<3, 3>(0, 0) = x.R;
  const Matrix6d world = T * body * T.transpose();
  double worst = 1.0;
  for (int k = 1; k <= 20; ++k) {
    const TimeNs t = k * 10'000'000;
    f.on_imu(t, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 9.80665));
    const NominalState now = f.state();
    ASSERT_TRUE(f.on_pose(t, now.p, now.R, world, true));
    f.on_imu(t + 1, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 9.80665));
    const Eigen::SelfAdjointEigenSolver<ErrorCovariance> eig(f.covariance());
    worst = std::min(worst, eig.eigenvalues().minCoeff());
  }
  EXPECT_GT(worst, 0.0) << "smallest eigenvalue of the covariance over the updates";
  EXPECT_EQ(f.counters().lidar_accepted, 20u);
}

// A pose whose roll, from the localizer's ground fit, is 0.2 deg off with 0.01 deg reported (a
// verge that changed since the map) fails the 6-dof gate; its position and yaw are right and are
// taken alone (3-dof gate), so the filter's lateral error does not grow while it lasts.
TEST(Eskf, APoseWithAWrongRollIsTakenForItsPositionAndYaw) {
  const sim::DriveLog log = drive(12.0);
  const sim::ImuSpec imu;
  Stream s = make_stream(log, imu, 5, 0.02, 0.04);
  for (Event& e : s.events) {
    if (e.is_imu) continue;
    const auto& o = e.pose.pose().orientation();
    const Eigen::Quaterniond q = Eigen::Quaterniond(o.w(), o.x(), o.y(), o.z()) *
                                 Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * M_PI / 180.0, Eigen::Vector3d::UnitX()));
    e.pose.pose().orientation().x(q.x());
    e.pose.pose().orientation().y(q.y());
    e.pose.pose().orientation().z(q.z());
    e.pose.pose().orientation().w(q.w());
    const double roll_var = std::pow(0.01 * M_PI / 180.0, 2);
    e.pose.covariance()[21] = roll_var;
  }
  Eskf f(config_for(imu));
  const RunErrors r = run(f, log, s, 2.0);
  std::printf("wrong roll: %llu accepted, %llu of them horizontal only, %llu rejected; max horizontal %.3f m\n",
              static_cast<unsigned long long>(f.counters().lidar_accepted),
              static_cast<unsigned long long>(f.counters().lidar_accepted_horizontal),
              static_cast<unsigned long long>(f.counters().lidar_rejected()), r.max_horizontal);
  EXPECT_GT(f.counters().lidar_accepted_horizontal, 30u);
  EXPECT_EQ(f.counters().lidar_rejected(), 0u);
  EXPECT_LT(r.max_horizontal, 0.15);
  msg::Pva out;
  ASSERT_TRUE(output_message(f, &out));
  EXPECT_EQ(out.status(), msg::STATUS_OK);
}

}  // namespace
}  // namespace milepost::eskf
