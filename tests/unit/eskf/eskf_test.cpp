// The ESKF on simulated drives: prediction, fusion of delayed LiDAR poses, consistency, gating,
// status, bias estimation and bad input.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>

#include "eskf_test_drive.hpp"

namespace milepost::eskf {
namespace {

using namespace milepost::eskf::testing;
using Eigen::Vector3d;

struct RunErrors {
  std::vector<double> nees;          // 9-dof, at every IMU output after warm-up
  double max_horizontal = 0.0;       // m
  double max_yaw_deg = 0.0;
  double final_yaw_deg = 0.0;
  double final_horizontal = 0.0;
};

// Feeds the stream and measures every output against the truth after `warmup_s`.
RunErrors run(Eskf& f, const sim::DriveLog& log, const Stream& s, double warmup_s = 5.0) {
  RunErrors r;
  start_at_truth(f, log, s.imu.front());
  const TimeNs t0 = s.imu.front().t;
  for (const Event& e : s.events) {
    if (e.is_imu && from_msg_time(e.imu.header().stamp()) == t0) continue;  // the start
    feed(f, e);
    if (!e.is_imu || !f.started() || to_seconds(f.time() - t0) < warmup_s) continue;
    const sim::TruthState truth = sim::interpolate(log.truth, f.time());
    const Eigen::Matrix<double, 9, 1> err = error9(f.state(), truth);
    const Eigen::Matrix<double, 9, 9> P = f.covariance().topLeftCorner<9, 9>();
    r.nees.push_back(err.dot(P.ldlt().solve(err)));
    r.final_horizontal = err.head<2>().norm();
    r.final_yaw_deg = std::abs(yaw_error_deg(f.state(), truth));
    r.max_horizontal = std::max(r.max_horizontal, r.final_horizontal);
    r.max_yaw_deg = std::max(r.max_yaw_deg, r.final_yaw_deg);
  }
  return r;
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

TEST(Eskf, PredictionOnANoiseFreeImuFollowsTheTrueTrajectory) {
  const sim::DriveLog log = drive(8.0);
  EskfConfig cfg = config_for(noise_free_imu());
  Eskf f(cfg);
  const Stream s = make_stream(log, noise_free_imu(), 1, 0.05, 0.1, /*pose_until=*/0.0);
  const RunErrors r = run(f, log, s, 0.0);
  ASSERT_GT(to_seconds(f.time() - s.imu.front().t), 7.0);
  std::printf("noise-free prediction over %.1f s: max horizontal error %.4f m, max yaw error %.5f deg\n",
              to_seconds(f.time() - s.imu.front().t), r.max_horizontal, r.max_yaw_deg);
  EXPECT_LT(r.max_horizontal, 0.02);
  EXPECT_LT(r.max_yaw_deg, 0.002);
  EXPECT_EQ(f.counters().imu_accepted, s.imu.size() - 1);  // all but the start sample
}

TEST(Eskf, DelayedLidarPosesKeepErrorsSmallAndNeesConsistent) {
  const sim::DriveLog log = drive(40.0);
  const sim::ImuSpec imu;  // tactical grade, biases included
  Eskf f(config_for(imu));
  const Stream s = make_stream(log, imu, 2, 0.05, 0.1);
  const RunErrors r = run(f, log, s);
  const double nees = mean(r.nees);
  std::printf("fusion: max horizontal %.3f m, max yaw %.3f deg, mean NEES %.2f (9 dof), %llu accepted, %llu delayed\n",
              r.max_horizontal, r.max_yaw_deg, nees, static_cast<unsigned long long>(f.counters().lidar_accepted),
              static_cast<unsigned long long>(f.counters().delayed_updates));
  EXPECT_LT(r.max_horizontal, 0.10);
  EXPECT_LT(r.max_yaw_deg, 0.15);
  EXPECT_GT(nees, 9.0 * 0.5);
  EXPECT_LT(nees, 9.0 * 1.6);
  EXPECT_GE(f.counters().lidar_accepted, 390u);
  EXPECT_EQ(f.counters().lidar_rejected(), 0u);
  EXPECT_EQ(f.counters().delayed_updates, f.counters().lidar_accepted);
  msg::Pva out;
  ASSERT_TRUE(f.output(&out));
  EXPECT_EQ(out.status(), msg::STATUS_OK);
  EXPECT_EQ(out.lidar_updates_accepted(), f.counters().lidar_accepted);
}

// Poses stamped between IMU samples (the step is split there) and on an IMU stamp.
class DelayedUpdate : public ::testing::TestWithParam<TimeNs> {};

TEST_P(DelayedUpdate, GivesTheStateOfAFilterFedInStampOrder) {
  const sim::DriveLog log = drive(6.0);
  const sim::ImuSpec imu;
  const Stream late = make_stream(log, imu, 3, 0.05, 0.1, 1e9, PoseNoise{}, GetParam());
  Stream in_order = late;
  for (Event& e : in_order.events) e.arrival = from_msg_time(e.is_imu ? e.imu.header().stamp() : e.pose.header().stamp());
  std::stable_sort(in_order.events.begin(), in_order.events.end(), [](const Event& a, const Event& b) {
    return a.arrival != b.arrival ? a.arrival < b.arrival : a.order < b.order;
  });
  Eskf a(config_for(imu)), b(config_for(imu));
  start_at_truth(a, log, late.imu.front());
  start_at_truth(b, log, late.imu.front());
  for (const Event& e : late.events) feed(a, e);
  for (const Event& e : in_order.events) feed(b, e);
  EXPECT_GT(a.counters().delayed_updates, 40u);
  EXPECT_GT(a.counters().lidar_accepted, 50u);
  EXPECT_EQ(a.counters().lidar_accepted, b.counters().lidar_accepted);
  ASSERT_EQ(a.time(), b.time());
  EXPECT_LT((a.state().p - b.state().p).norm(), 1e-9);
  EXPECT_LT((a.state().v - b.state().v).norm(), 1e-9);
  EXPECT_LT(so3::log(a.state().R.transpose() * b.state().R).norm(), 1e-12);
  EXPECT_LT((a.state().bg - b.state().bg).norm(), 1e-12);
  EXPECT_LT((a.covariance() - b.covariance()).norm(), 1e-12);
  // Also inside the history: the state at a past scan time.
  NominalState xa, xb;
  const TimeNs t = a.time() - 300'000'000;
  ASSERT_TRUE(a.state_at(t, &xa));
  ASSERT_TRUE(b.state_at(t, &xb));
  EXPECT_LT((xa.p - xb.p).norm(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Eskf, DelayedUpdate, ::testing::Values(TimeNs{3'000'000}, TimeNs{0}));

// With lidar.apply_delay_s, the outputs do not depend on when within the delay a pose arrives:
// the property a paced replay relies on to reproduce an offline run.
TEST(Eskf, ApplyDelayMakesEveryOutputIndependentOfThePoseArrivalTime) {
  const sim::DriveLog log = drive(6.0);
  const sim::ImuSpec imu;
  const Stream base = make_stream(log, imu, 5, 0.0, 0.0);
  auto arriving_after = [&](double delay_s) {
    Stream s = base;
    for (Event& e : s.events) {
      if (!e.is_imu) e.arrival = from_msg_time(e.pose.header().stamp()) + from_seconds(delay_s);
    }
    std::stable_sort(s.events.begin(), s.events.end(), [](const Event& a, const Event& b) {
      return a.arrival != b.arrival ? a.arrival < b.arrival : a.order < b.order;
    });
    return s;
  };
  const Stream soon = arriving_after(0.002), late = arriving_after(0.045);
  auto outputs = [&](const Stream& s, double apply_delay_s) {
    EskfConfig c = config_for(imu);
    c.lidar.apply_delay_s = apply_delay_s;
    Eskf f(c);
    start_at_truth(f, log, s.imu.front());
    std::vector<Eigen::Vector3d> out;
    for (const Event& e : s.events) {
      feed(f, e);
      if (e.is_imu && f.started()) out.push_back(f.state().p);
    }
    EXPECT_EQ(f.counters().lidar_after_apply_time, 0u);
    EXPECT_GT(f.counters().lidar_accepted, 50u);
    return out;
  };
  const auto a = outputs(soon, 0.05), b = outputs(late, 0.05);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "output " << i;
  // Applied on arrival instead, the outputs between a pose's stamp and its arrival differ.
  const auto c = outputs(soon, 0.0), d = outputs(late, 0.0);
  ASSERT_EQ(c.size(), d.size());
  double largest = 0.0;
  for (size_t i = 0; i < c.size(); ++i) largest = std::max(largest, (c[i] - d[i]).norm());
  EXPECT_GT(largest, 1e-4);
}

// A filter started overconfident and 1 m off rejects every correct pose at the gate; after five
// agreeing rejections it widens its covariance and takes them (the recovery), and without the
// recovery it never does. Recovered: within three of the poses' 5 cm standard deviations.
TEST(Eskf, AgreeingRejectionsInARowRecoverAnOverconfidentFilter) {
  const sim::DriveLog log = drive(8.0);
  const sim::ImuSpec imu;
  const Stream s = make_stream(log, imu, 9, 0.02, 0.04);
  auto run_with = [&](int recover_after) {
    EskfConfig c = config_for(imu);
    c.lidar.ungated_updates_after_start = 0;
    c.lidar.recover_after_rejections = recover_after;
    Eskf f(c);
    ErrorCovariance P = ErrorCovariance::Identity() * 1e-6;
    NominalState x = truth_state(sim::interpolate(log.truth, s.imu.front().t));
    x.p.x() += 1.0;
    f.start(s.imu.front().t, x, P, s.imu.front().angular_velocity, s.imu.front().specific_force);
    for (const Event& e : s.events) feed(f, e);
    const NominalState truth = truth_state(sim::interpolate(log.truth, f.time()));
    return std::make_pair((f.state().p - truth.p).norm(), f.counters());
  };
  const auto [error_on, on] = run_with(5);
  EXPECT_EQ(on.lidar_recoveries, 1u);
  EXPECT_EQ(on.lidar_rejected_gate, 5u);
  EXPECT_LT(error_on, 0.15);
  const auto [error_off, off] = run_with(0);
  EXPECT_EQ(off.lidar_recoveries, 0u);
  // Every pose refused whole by the gate; once the covariance has grown over the drift, x/y/yaw
  // alone pass their own gate (the filter's attitude is what refuses the whole pose).
  EXPECT_EQ(off.lidar_accepted - off.lidar_accepted_horizontal, 0u) << "every pose refused whole by the gate";
  EXPECT_GT(error_off, 0.5);
}

// The same run of agreeing rejections from poses the localizer marked DEGRADED (flat or
// multi-modal) is no evidence against the INS: no recovery, the filter keeps its own counsel.
TEST(Eskf, DegradedPosesThatDisagreeDoNotTriggerTheRecovery) {
  const sim::DriveLog log = drive(8.0);
  const sim::ImuSpec imu;
  Stream s = make_stream(log, imu, 9, 0.02, 0.04);
  for (Event& e : s.events) {
    if (!e.is_imu) e.pose.status(msg::STATUS_DEGRADED);
  }
  EskfConfig c = config_for(imu);
  c.lidar.ungated_updates_after_start = 0;
  c.lidar.recover_after_rejections = 5;
  Eskf f(c);
  NominalState x = truth_state(sim::interpolate(log.truth, s.imu.front().t));
  x.p.x() += 1.0;
  f.start(s.imu.front().t, x, ErrorCovariance::Identity() * 1e-6, s.imu.front().angular_velocity,
          s.imu.front().specific_force);
  for (const Event& e : s.events) feed(f, e);
  EXPECT_EQ(f.counters().lidar_recoveries, 0u);
  EXPECT_EQ(f.counters().lidar_accepted - f.counters().lidar_accepted_horizontal, 0u);
  EXPECT_GT(f.counters().lidar_rejected_gate, 50u);
}

TEST(Eskf, PoseOlderThanTheHistoryIsRejectedAndCounted) {
  const sim::DriveLog log = drive(4.0);
  const sim::ImuSpec imu;
  EskfConfig cfg = config_for(imu);
  cfg.history_s = 0.2;
  Eskf f(cfg);
  // Poses 0.3 s late with a 0.2 s history: none can be applied.
  const Stream s = make_stream(log, imu, 4, 0.3, 0.31);
  start_at_truth(f, log, s.imu.front());
  size_t poses = 0;
  for (const Event& e : s.events) {
    if (e.arrival > s.imu.back().t) break;  // after the drive, the history no longer moves
    feed(f, e);
    poses += e.is_imu ? 0 : 1;
  }
  EXPECT_EQ(f.counters().lidar_rejected_too_old, poses);
  EXPECT_EQ(f.counters().lidar_accepted, 0u);
}

TEST(Eskf, GateRejectsAFiveMetreOutlierAndCountsIt) {
  const sim::DriveLog log = drive(12.0);
  const sim::ImuSpec imu;
  Eskf f(config_for(imu));
  Stream s = make_stream(log, imu, 5, 0.05, 0.1);
  // One pose at ~8 s shifted 5 m to the left of the truck.
  int outliers = 0;
  for (Event& e : s.events) {
    if (e.is_imu || std::abs(to_seconds(from_msg_time(e.pose.header().stamp()) - s.imu.front().t) - 8.0) > 0.05) continue;
    const sim::TruthState t = sim::interpolate(log.truth, from_msg_time(e.pose.header().stamp()));
    const Vector3d left = t.orientation * Vector3d(0.0, 5.0, 0.0);
    e.pose.pose().position().x(e.pose.pose().position().x() + left.x());
    e.pose.pose().position().y(e.pose.pose().position().y() + left.y());
    ++outliers;
  }
  ASSERT_EQ(outliers, 1);
  const RunErrors r = run(f, log, s);
  EXPECT_EQ(f.counters().lidar_rejected_gate, 1u);
  EXPECT_LT(r.max_horizontal, 0.10);
  msg::Pva out;
  ASSERT_TRUE(f.output(&out));
  EXPECT_EQ(out.lidar_updates_rejected(), 1u);

  // Without the gate the same outlier pulls the estimate tens of centimetres off.
  EskfConfig open = config_for(imu);
  open.lidar.gating = false;
  Eskf g(open);
  const RunErrors r2 = run(g, log, s);
  EXPECT_EQ(g.counters().lidar_rejected_gate, 0u);
  EXPECT_GT(r2.max_horizontal, 0.3);
}

TEST(Eskf, CovarianceGrowsWithoutLidarAndStatusGoesDegradedThenLost) {
  const sim::DriveLog log = drive(12.0);
  const sim::ImuSpec imu;
  EskfConfig cfg = config_for(imu);
  Eskf f(cfg);
  const Stream s = make_stream(log, imu, 6, 0.05, 0.1, /*pose_until=*/5.0);
  start_at_truth(f, log, s.imu.front());
  const TimeNs t0 = s.imu.front().t;
  double last_std = 0.0;
  bool grew = true, saw_degraded = false, saw_lost = false, ok_before = false;
  TimeNs degraded_at = 0, lost_at = 0;
  for (const Event& e : s.events) {
    feed(f, e);
    if (!e.is_imu) continue;
    const double t = to_seconds(f.time() - t0);
    const EskfStatus st = f.status();
    if (t > 4.0 && t < 5.0) ok_before = ok_before || st.status == msg::STATUS_OK;
    if (t > 5.3) {
      // After the last pose has landed, the position uncertainty only grows.
      if (last_std > 0.0 && st.position_std_m < last_std) grew = false;
      last_std = st.position_std_m;
    }
    // (DEGRADED from the start until the first confident pose, then OK.)
    if (st.status == msg::STATUS_DEGRADED && t > 4.0 && !saw_degraded) saw_degraded = true, degraded_at = f.time();
    if (st.status == msg::STATUS_LOST && !saw_lost) {
      saw_lost = true;
      lost_at = f.time();
      EXPECT_EQ(st.reason, msg::REASON_MEASUREMENT_TIMEOUT);
    }
  }
  EXPECT_TRUE(ok_before);
  EXPECT_TRUE(grew);
  ASSERT_TRUE(saw_degraded);
  ASSERT_TRUE(saw_lost);
  EXPECT_LT(degraded_at, lost_at);
  // The last pose is stamped just before 5 s; DEGRADED after 0.5 s more, LOST after 3 s.
  EXPECT_NEAR(to_seconds(degraded_at - t0), 4.903 + cfg.status.degraded_after_s, 0.02);
  EXPECT_NEAR(to_seconds(lost_at - t0), 4.903 + cfg.status.lost_after_s, 0.02);
  EXPECT_GT(last_std, 0.05);
  msg::Pva out;
  ASSERT_TRUE(f.output(&out));
  EXPECT_EQ(out.status(), msg::STATUS_LOST);
  EXPECT_NEAR(out.time_since_lidar(), to_seconds(f.time() - t0) - 4.903, 0.011);
}

// Started with its vertical velocity 0.5 m/s off and no LiDAR pose, the filter keeps its height
// with the road constraint (the truck does not move along its own vertical); without it the
// height drifts away at that speed.
TEST(Eskf, TheRoadConstraintKeepsTheHeightOfAFilterStartedWithAVerticalVelocityError) {
  const sim::DriveLog log = drive(8.0);
  const sim::ImuSpec imu;
  auto height_error_after = [&](bool road) {
    EskfConfig cfg = config_for(imu);
    cfg.road.zero_vertical_velocity = road;
    Eskf f(cfg);
    const Stream s = make_stream(log, imu, 6, 0.05, 0.1, /*pose_until=*/0.0);
    start_at_truth(f, log, s.imu.front());
    NominalState x = f.state();
    x.v.z() += 0.5;
    ErrorCovariance P = f.covariance();
    P(kV + 2, kV + 2) = 1.0;
    f.start(s.imu.front().t, x, P, s.imu.front().angular_velocity, s.imu.front().specific_force);
    for (const Event& e : s.events) feed(f, e);
    return std::abs(f.state().p.z() - sim::interpolate(log.truth, f.time()).position.z());
  };
  const double with = height_error_after(true), without = height_error_after(false);
  EXPECT_GT(without, 2.0);
  EXPECT_LT(with, 0.2);
}

TEST(Eskf, CovarianceTooLargeIsLostEvenWithRecentUpdates) {
  const sim::DriveLog log = drive(3.0);
  const sim::ImuSpec imu;
  Eskf f(config_for(imu));
  const Stream s = make_stream(log, imu, 7, 0.05, 0.1);
  ErrorCovariance P = ErrorCovariance::Identity() * 25.0;  // 5 m
  f.start(s.imu.front().t, truth_state(sim::interpolate(log.truth, s.imu.front().t)), P, s.imu.front().angular_velocity,
          s.imu.front().specific_force);
  const EskfStatus st = f.status();
  EXPECT_EQ(st.status, msg::STATUS_LOST);
  EXPECT_EQ(st.reason, msg::REASON_COVARIANCE_TOO_LARGE);
}

// With a constant gyro bias, a 10 s LiDAR outage after 30 s of updates.
double heading_error_after_outage(bool estimate_bias) {
  const sim::DriveLog log = drive(40.0);
  sim::ImuSpec imu;
  EskfConfig cfg = config_for(imu);
  cfg.estimate_gyro_bias = estimate_bias;
  cfg.estimate_accel_bias = estimate_bias;
  Eskf f(cfg);
  Stream s = make_stream(log, imu, 8, 0.05, 0.1, /*pose_until=*/30.0);
  const Vector3d bias(0.0005, -0.0005, 0.002);  // rad/s, ten times the tactical grade's spread
  for (Event& e : s.events) {
    if (!e.is_imu) continue;
    auto& w = e.imu.angular_velocity();
    w.x(w.x() + bias.x());
    w.y(w.y() + bias.y());
    w.z(w.z() + bias.z());
  }
  const RunErrors r = run(f, log, s);
  std::printf("gyro bias %s: heading error after a 10 s outage %.3f deg, bias estimate z %.5f rad/s\n",
              estimate_bias ? "estimated" : "not estimated", r.final_yaw_deg, f.state().bg.z());
  if (estimate_bias) {
    EXPECT_NEAR(f.state().bg.z(), bias.z() + s.imu.front().gyro_bias.z(), 2e-4);
  }
  return r.final_yaw_deg;
}

TEST(Eskf, GyroBiasEstimationReducesTheHeadingErrorWithAConstantBias) {
  const double off = heading_error_after_outage(false);
  const double on = heading_error_after_outage(true);
  EXPECT_GT(off, 0.8);  // 0.002 rad/s over 10 s is 1.15 deg
  EXPECT_LT(on, 0.25 * off);
}

TEST(Eskf, BadImuIsRejectedAndCounted) {
  const sim::DriveLog log = drive(2.0);
  const sim::ImuSpec imu;
  Eskf f(config_for(imu));
  const Stream s = make_stream(log, imu, 9, 0.05, 0.1, 0.0);
  start_at_truth(f, log, s.imu.front());
  for (size_t i = 1; i < 50; ++i) ASSERT_TRUE(f.on_imu(s.events[i].imu));
  const NominalState before = f.state();
  const TimeNs t = f.time();
  msg::Imu nan = s.events[50].imu;
  nan.angular_velocity().y(std::nan(""));
  EXPECT_FALSE(f.on_imu(nan));
  msg::Imu inf = s.events[50].imu;
  inf.linear_acceleration().z(INFINITY);
  EXPECT_FALSE(f.on_imu(inf));
  EXPECT_FALSE(f.on_imu(s.events[49].imu));  // duplicate stamp
  EXPECT_FALSE(f.on_imu(s.events[30].imu));  // older
  EXPECT_EQ(f.counters().imu_rejected_invalid, 2u);
  EXPECT_EQ(f.counters().imu_rejected_duplicate, 1u);
  EXPECT_EQ(f.counters().imu_rejected_out_of_order, 1u);
  EXPECT_EQ(f.time(), t);
  EXPECT_EQ(f.state().p, before.p);
  EXPECT_TRUE(f.on_imu(s.events[50].imu));
  EXPECT_GT(f.time(), t);
}

TEST(Eskf, BadLidarPoseIsRejectedAndCounted) {
  const sim::DriveLog log = drive(2.0);
  const sim::ImuSpec imu;
  Eskf f(config_for(imu));
  const Stream s = make_stream(log, imu, 10, 0.0, 0.0);
  start_at_truth(f, log, s.imu.front());
  for (size_t i = 0; i < 60; ++i) {
    if (s.events[i].is_imu) f.on_imu(s.events[i].imu);
  }
  msg::LidarPose good;
  for (const Event& e : s.events) {
    if (!e.is_imu && from_msg_time(e.pose.header().stamp()) < f.time()) good = e.pose;
  }
  msg::LidarPose nan = good;
  nan.pose().position().x(std::nan(""));
  EXPECT_FALSE(f.on_lidar_pose(nan));
  msg::LidarPose bad_q = good;
  bad_q.pose().orientation().w(3.0);
  EXPECT_FALSE(f.on_lidar_pose(bad_q));
  msg::LidarPose lost = good;
  lost.status(msg::STATUS_LOST);
  EXPECT_FALSE(f.on_lidar_pose(lost));
  msg::LidarPose far_future = good;
  far_future.header().stamp(to_msg_time(f.time() + from_seconds(2.0)));
  EXPECT_FALSE(f.on_lidar_pose(far_future));
  EXPECT_TRUE(f.on_lidar_pose(good));
  EXPECT_FALSE(f.on_lidar_pose(good));  // the same stamp again
  EXPECT_EQ(f.counters().lidar_rejected_invalid, 2u);
  EXPECT_EQ(f.counters().lidar_rejected_status, 1u);
  EXPECT_EQ(f.counters().lidar_rejected_future, 1u);
  EXPECT_EQ(f.counters().lidar_rejected_duplicate, 1u);
  EXPECT_EQ(f.counters().lidar_accepted, 1u);
}

TEST(Eskf, PoseWithoutZRollPitchVarianceUsesTheConfiguredDefaults) {
  const sim::DriveLog log = drive(3.0);
  const sim::ImuSpec imu;
  EskfConfig cfg = config_for(imu);
  Eskf f(cfg);
  Stream s = make_stream(log, imu, 11, 0.05, 0.1);
  // Only x, y and yaw (and their correlations) are provided, as from the pose search.
  for (Event& e : s.events) {
    if (e.is_imu) continue;
    for (int i : {2, 3, 4}) {
      for (int j = 0; j < 6; ++j) {
        e.pose.covariance()[static_cast<size_t>(i * 6 + j)] = 0.0;
        e.pose.covariance()[static_cast<size_t>(j * 6 + i)] = 0.0;
      }
    }
    e.pose.covariance()[1] = e.pose.covariance()[6] = 1e-4;  // x-y correlation
  }
  const RunErrors r = run(f, log, s, 1.0);
  EXPECT_EQ(f.counters().lidar_rejected(), 0u);
  EXPECT_GT(f.counters().lidar_accepted, 20u);
  EXPECT_LT(r.max_horizontal, 0.1);
  // z is held near the default's level, not collapsed to a few centimetres and not left to grow.
  EXPECT_LT(std::sqrt(f.covariance()(kP + 2, kP + 2)), cfg.lidar.default_z_std_m);
  EXPECT_GT(std::sqrt(f.covariance()(kP + 2, kP + 2)), 0.2 * cfg.lidar.default_z_std_m);
}

TEST(Eskf, StateAtInterpolatesBetweenSteps) {
  const sim::DriveLog log = drive(2.0);
  const sim::ImuSpec imu = noise_free_imu();
  Eskf f(config_for(imu));
  const Stream s = make_stream(log, imu, 12, 0.05, 0.1, 0.0);
  start_at_truth(f, log, s.imu.front());
  for (size_t i = 1; i < 100; ++i) f.on_imu(s.events[i].imu);
  NominalState x;
  const TimeNs t = f.time() - 253'000'000;
  ASSERT_TRUE(f.state_at(t, &x));
  const sim::TruthState truth = sim::interpolate(log.truth, t);
  EXPECT_LT((x.p - truth.position).norm(), 0.01);
  EXPECT_FALSE(f.state_at(f.time() + 1, &x));
  EXPECT_FALSE(f.state_at(s.imu.front().t - 1, &x));
}

}  // namespace
}  // namespace milepost::eskf

namespace milepost::eskf {
namespace {

using namespace milepost::eskf::testing;

TEST(Eskf, LongImuGapRestartsTheFilterAndShortOnesAreCounted) {
  const sim::DriveLog log = drive(6.0);
  const sim::ImuSpec imu;
  Eskf f(config_for(imu));
  const Stream s = make_stream(log, imu, 13, 0.05, 0.1, 0.0);
  start_at_truth(f, log, s.imu.front());
  for (size_t i = 1; i < 100; ++i) f.on_imu(s.events[i].imu);
  f.on_imu(s.events[110].imu);  // 0.11 s: a gap, still propagated
  EXPECT_EQ(f.counters().imu_gaps, 1u);
  EXPECT_TRUE(f.started());
  f.on_imu(s.events[300].imu);  // 1.9 s: beyond imu.reset_gap_s
  EXPECT_EQ(f.counters().resets, 1u);
  EXPECT_FALSE(f.started());
  EXPECT_EQ(f.status().reason, msg::REASON_NOT_INITIALIZED);
}

}  // namespace
}  // namespace milepost::eskf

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
  EXPECT_TRUE(f.on_lidar_pose(pose));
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
    EXPECT_TRUE(f.on_lidar_pose(pose));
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

msg::GnssFix fix_message(const sim::GnssSample& g) {
  msg::GnssFix m;
  m.header().stamp(to_msg_time(g.t));
  m.fix_type(g.fix ? msg::GNSS_SINGLE : msg::GNSS_NO_FIX);
  m.latitude(g.latitude);
  m.longitude(g.longitude);
  m.altitude(g.altitude);
  m.position_covariance()[0] = m.position_covariance()[4] = g.horizontal_sigma * g.horizontal_sigma;
  m.position_covariance()[8] = g.vertical_sigma * g.vertical_sigma;
  return m;
}

TEST(Eskf, StartsFromNoisyGnssThenLidarPosesBringItToOk) {
  const sim::DriveLog log = drive(15.0);
  const sim::ImuSpec imu;
  EskfConfig cfg = config_for(imu);
  cfg.bootstrap.use_lidar_pose = false;  // the localizer needs a prior first
  Eskf f(cfg);
  Stream s = make_stream(log, imu, 14, 0.05, 0.1);
  const TimeNs t0 = s.imu.front().t;
  // LiDAR poses only from 4 s on, as if the localizer started from the GNSS prior.
  s.events.erase(std::remove_if(s.events.begin(), s.events.end(),
                                [&](const Event& e) {
                                  return !e.is_imu && from_msg_time(e.pose.header().stamp()) < t0 + 4'000'000'000;
                                }),
                 s.events.end());
  const std::vector<sim::GnssSample> fixes = sim::simulate_gnss(log.truth, sim::GnssSpec{}, 14);
  size_t next_fix = 0;
  msg::LocalizationStatus at_start = msg::STATUS_OK;
  for (const Event& e : s.events) {
    const TimeNs arrival = e.arrival;
    while (next_fix < fixes.size() && fixes[next_fix].t <= arrival) f.on_gnss(fix_message(fixes[next_fix++]));
    const bool was_started = f.started();
    feed(f, e);
    if (!was_started && f.started()) {
      at_start = f.status().status;
      const sim::TruthState truth = sim::interpolate(log.truth, f.time());
      // Metre-level GNSS: the start is within a few sigma of the truth.
      EXPECT_LT((f.state().p - truth.position).head<2>().norm(), 5.0);
      EXPECT_LT(std::abs(yaw_error_deg(f.state(), truth)), 10.0);
    }
  }
  ASSERT_TRUE(f.started());
  EXPECT_EQ(f.bootstrap_source(), BootstrapSource::GnssCourse);
  EXPECT_NE(at_start, msg::STATUS_OK);
  EXPECT_EQ(f.counters().lidar_rejected(), 0u);
  const sim::TruthState truth = sim::interpolate(log.truth, f.time());
  EXPECT_LT((f.state().p - truth.position).head<2>().norm(), 0.1);
  EXPECT_LT(std::abs(yaw_error_deg(f.state(), truth)), 0.15);
  EXPECT_EQ(f.status().status, msg::STATUS_OK);
}

// The GNSS course gives the start both its heading and its velocity's direction: the first pose
// that corrects the heading turns the velocity with it. Otherwise the velocity keeps the course's
// error (speed times about 2 deg at 14 m/s: 0.5 m/s across the road) and the position drifts off
// the road between poses until the gate rejects the poses that would correct it.
TEST(Eskf, APoseThatCorrectsTheGnssCourseTurnsTheVelocityWithIt) {
  const sim::DriveLog log = drive(12.0, 14.0, 3);
  const sim::ImuSpec imu;
  EskfConfig cfg = config_for(imu);
  cfg.bootstrap.use_lidar_pose = false;
  Eskf f(cfg);
  // Poses from the start on (the localizer's first ones, from the GNSS prior).
  const Stream s = make_stream(log, imu, 5, 0.05, 0.1);
  const std::vector<sim::GnssSample> fixes = sim::simulate_gnss(log.truth, sim::GnssSpec{}, 5);
  size_t next_fix = 0;
  auto across_error = [&] {  // velocity error across the truth's course, m/s
    const sim::TruthState truth = sim::interpolate(log.truth, f.time());
    const Vector3d v = truth_state(truth).v;
    const Vector3d across(-v.y(), v.x(), 0.0);
    return std::abs((v - f.state().v).dot(across.normalized()));
  };
  double at_start = -1.0, after_pose = -1.0;
  for (const Event& e : s.events) {
    while (next_fix < fixes.size() && fixes[next_fix].t <= e.arrival) f.on_gnss(fix_message(fixes[next_fix++]));
    const bool was_started = f.started();
    feed(f, e);
    if (!was_started && f.started()) at_start = across_error();
    if (after_pose < 0.0 && f.counters().lidar_accepted == 1) {
      after_pose = across_error();
      break;
    }
  }
  ASSERT_EQ(f.bootstrap_source(), BootstrapSource::GnssCourse);
  std::printf("velocity error across the course: %.3f m/s at the start, %.3f m/s after the first pose\n", at_start,
              after_pose);
  ASSERT_GT(at_start, 0.15) << "the course is metre-level GNSS: its error shows in the velocity";
  EXPECT_LT(after_pose, 0.1 * at_start);
}

// The wide search of one scan at a GNSS start can settle on a wrong mode metres along the road and
// call it OK (urban_8 seed 2: 1.8 m ahead with 0.15 m reported; the filter took it and the
// following scans, searched around it, agreed). Here the first scans' poses are 1.8 m ahead,
// 1.8 m behind and right, in turn, all OK with 0.15 m along the road: the start is confirmed only
// by three confident poses in a row that agree, and none of the wrong ones moves the filter.
// With start_agreement_poses 1 the first wrong pose confirms the start.
TEST(Eskf, AGnssStartIsConfirmedOnlyByConfidentPosesThatAgree) {
  const sim::DriveLog log = drive(8.0);
  const sim::ImuSpec imu;
  // Returns the largest error while the status said OK.
  // `reconfirm` (status.reconfirm_poses) also keeps a start DEGRADED past its first confident pose.
  auto run = [&](int agreement, int reconfirm, double* worst_ok, double* at_end, uint64_t* held) {
    EskfConfig cfg = config_for(imu);
    cfg.bootstrap.use_lidar_pose = false;
    cfg.lidar.start_agreement_poses = agreement;
    cfg.status.reconfirm_poses = reconfirm;
    Eskf f(cfg);
    PoseNoise noise;
    noise.xy_std = 0.01;
    Stream s = make_stream(log, imu, 21, 0.05, 0.1, 1e9, noise);
    const TimeNs t0 = s.imu.front().t;
    int pose = 0;
    for (Event& e : s.events) {
      if (e.is_imu) continue;
      const TimeNs t = from_msg_time(e.pose.header().stamp());
      if (t < t0 + 1'000'000'000) continue;
      const double shift = pose == 0 ? 1.8 : pose == 2 ? -1.8 : 0.0;  // scans 1 and 3 of the start
      ++pose;
      const sim::TruthState truth = sim::interpolate(log.truth, t);
      const Vector3d along = truth.orientation * Vector3d::UnitX();
      e.pose.pose().position().x(e.pose.pose().position().x() + shift * along.x());
      e.pose.pose().position().y(e.pose.pose().position().y() + shift * along.y());
      e.pose.covariance()[0] = 0.15 * 0.15;  // along the body x axis
    }
    const std::vector<sim::GnssSample> fixes = sim::simulate_gnss(log.truth, sim::GnssSpec{}, 21);
    size_t next_fix = 0;
    bool ok = false;
    *worst_ok = 0.0;
    for (const Event& e : s.events) {
      while (next_fix < fixes.size() && fixes[next_fix].t <= e.arrival) f.on_gnss(fix_message(fixes[next_fix++]));
      feed(f, e);
      if (!e.is_imu || !f.started()) continue;
      const double err = (f.state().p - sim::interpolate(log.truth, f.time()).position).head<2>().norm();
      if (f.status().status != msg::STATUS_OK) continue;
      ok = true;
      *worst_ok = std::max(*worst_ok, err);
    }
    *at_end = (f.state().p - sim::interpolate(log.truth, f.time()).position).head<2>().norm();
    *held = f.counters().lidar_held_for_start;
    return ok;
  };
  double worst = 0.0, end = 0.0;
  uint64_t held = 0;
  ASSERT_TRUE(run(3, 2, &worst, &end, &held));
  EXPECT_EQ(held, 5u);  // scans 1-5: the wrong ones break every run of three until scans 4-6
  EXPECT_LT(end, 0.05);
  EXPECT_LT(worst, 0.2);  // never OK on a wrong mode
  double worst_one = 0.0, end_one = 0.0;
  uint64_t held_one = 0;
  ASSERT_TRUE(run(1, 0, &worst_one, &end_one, &held_one));
  EXPECT_EQ(held_one, 0u);
  EXPECT_GT(worst_one, 1.0) << "the first wrong pose confirmed the start: OK while 1.8 m off";
}

// OK promises that the filter's own 3-sigma bound lies within the benchmark's thresholds: over a
// stretch where the poses say nothing along the road (flat, 5 m, DEGRADED) the along-road std
// grows while the lateral stays at centimetres, and the status turns DEGRADED
// (COVARIANCE_TOO_LARGE) once it passes a third of 0.5 m, long before the largest axis reaches
// 0.3 m, the old threshold (a dead-reckoned state 0.6 m off with 0.21 m reported said OK).
TEST(Eskf, StatusTurnsDegradedWhenThreeSigmaAlongTheRoadPassesTheThreshold) {
  const sim::DriveLog log = drive(60.0);
  const sim::ImuSpec imu;
  Eskf f(config_for(imu));
  Stream s = make_stream(log, imu, 31, 0.05, 0.1);
  const TimeNs t0 = s.imu.front().t;
  for (Event& e : s.events) {
    if (e.is_imu || from_msg_time(e.pose.header().stamp()) < t0 + 10'000'000'000) continue;
    e.pose.status(msg::STATUS_DEGRADED);
    e.pose.covariance()[0] = 25.0;  // body x: 5 m, the flat axis
    for (int i = 1; i < 6; ++i) e.pose.covariance()[i] = e.pose.covariance()[i * 6] = 0.0;
  }
  start_at_truth(f, log, s.imu.front());
  bool ok_below = true, degraded_above = true, crossed = false;
  double largest_at_cross = 0.0;
  for (const Event& e : s.events) {
    feed(f, e);
    if (!e.is_imu || to_seconds(f.time() - t0) < 2.0) continue;
    const EskfStatus st = f.status();
    // Below the threshold before it first passes it: once past, the filter waits for confident
    // poses (status.reconfirm_poses), which this drive no longer has, even where the road's turn
    // brings the along-road std below it again.
    if (!crossed && st.longitudinal_std_m < 0.16) ok_below = ok_below && st.status == msg::STATUS_OK;
    if (st.longitudinal_std_m > 0.17) {
      degraded_above = degraded_above && st.status == msg::STATUS_DEGRADED && st.reason == msg::REASON_COVARIANCE_TOO_LARGE;
      if (!crossed) largest_at_cross = st.position_std_m;
      crossed = true;
    }
    EXPECT_LT(st.lateral_std_m, 0.067);
  }
  ASSERT_TRUE(crossed) << "the along-road std never grew past 0.17 m";
  EXPECT_TRUE(ok_below);
  EXPECT_TRUE(degraded_above);
  EXPECT_LT(largest_at_cross, 0.3);
}

// The start does not settle with status OK on what flat or multi-modal poses gave it: a filter fed
// DEGRADED poses only says DEGRADED (not initialized) however small its covariance has become,
// and OK from the first confident pose on.
TEST(Eskf, StaysDegradedUntilAConfidentPoseIsAccepted) {
  const sim::DriveLog log = drive(6.0);
  const sim::ImuSpec imu;
  Eskf f(config_for(imu));
  Stream s = make_stream(log, imu, 8, 0.05, 0.1);
  const TimeNs t0 = s.imu.front().t;
  for (Event& e : s.events) {
    if (!e.is_imu && from_msg_time(e.pose.header().stamp()) < t0 + 3'000'000'000) e.pose.status(msg::STATUS_DEGRADED);
  }
  start_at_truth(f, log, s.imu.front());
  bool degraded_all_along = true, ok_after = false;
  double smallest_std = 1e9;
  for (const Event& e : s.events) {
    feed(f, e);
    if (!e.is_imu) continue;
    const double t = to_seconds(f.time() - t0);
    const EskfStatus st = f.status();
    if (t > 1.0 && t < 3.0) {
      degraded_all_along = degraded_all_along && st.status == msg::STATUS_DEGRADED && st.reason == msg::REASON_NOT_INITIALIZED;
      smallest_std = std::min(smallest_std, st.position_std_m);
    }
    if (t > 3.5) ok_after = st.status == msg::STATUS_OK;
  }
  EXPECT_GT(f.counters().lidar_accepted, 20u);
  EXPECT_LT(smallest_std, 0.1) << "the covariance alone would have said OK";
  EXPECT_TRUE(degraded_all_along);
  EXPECT_TRUE(ok_after);
}

// After a covariance too large for OK (10 s of poses that say nothing along the road), one
// confident pose shrinks it below the thresholds at once, while the drift the INS gathered is
// still in the state; with status.reconfirm_poses (2) the filter stays DEGRADED until the second
// confident pose is accepted, and with 0 it is OK from the first.
TEST(Eskf, AfterACovarianceTooLargeTwoConfidentPosesBringItBackToOk) {
  const sim::DriveLog log = drive(25.0);
  const sim::ImuSpec imu;
  Stream s = make_stream(log, imu, 12, 0.05, 0.1);
  const TimeNs t0 = s.imu.front().t;
  const TimeNs flat_from = t0 + 5'000'000'000, flat_to = t0 + 15'000'000'000;
  for (Event& e : s.events) {
    const TimeNs t = e.is_imu ? 0 : from_msg_time(e.pose.header().stamp());
    if (e.is_imu || t < flat_from || t >= flat_to) continue;
    e.pose.status(msg::STATUS_DEGRADED);
    e.pose.covariance()[0] = 25.0;  // body x: 5 m, the flat axis
    for (int i = 1; i < 6; ++i) e.pose.covariance()[i] = e.pose.covariance()[i * 6] = 0.0;
  }
  for (int reconfirm : {2, 0}) {
    EskfConfig c = config_for(imu);
    c.status.reconfirm_poses = reconfirm;
    Eskf f(c);
    start_at_truth(f, log, s.imu.front());
    bool degraded_before = false;
    std::vector<int> after;  // the status after each confident pose of the end, while the std is small
    for (const Event& e : s.events) {
      const uint64_t accepted = f.counters().lidar_accepted;
      feed(f, e);
      if (e.is_imu) continue;
      const TimeNs t = from_msg_time(e.pose.header().stamp());
      const EskfStatus st = f.status();
      if (t < flat_to && t > flat_to - 1'000'000'000) {
        degraded_before = st.status == msg::STATUS_DEGRADED && st.longitudinal_std_m > 0.167;
      }
      if (t >= flat_to && f.counters().lidar_accepted > accepted && after.size() < 3) {
        EXPECT_LT(st.longitudinal_std_m, 0.167) << "one confident pose brings the std below the threshold";
        after.push_back(st.status);
      }
    }
    ASSERT_TRUE(degraded_before);
    ASSERT_EQ(after.size(), 3u);
    if (reconfirm == 2) {
      EXPECT_EQ(after[0], msg::STATUS_DEGRADED);
      EXPECT_EQ(after[1], msg::STATUS_OK);
    } else {
      EXPECT_EQ(after[0], msg::STATUS_OK);
    }
    EXPECT_EQ(after[2], msg::STATUS_OK);
  }
}

}  // namespace
}  // namespace milepost::eskf
namespace milepost::eskf {
namespace {

using namespace milepost::eskf::testing;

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
  ASSERT_TRUE(f.output(&out));
  EXPECT_EQ(out.status(), msg::STATUS_OK);
}

}  // namespace
}  // namespace milepost::eskf
