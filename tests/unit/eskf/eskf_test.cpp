// The ESKF on simulated drives: prediction, fusion of delayed LiDAR poses, consistency, gating,
// covariance growth, bias estimation and bad input.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>

#include "eskf_test_drive.hpp"

namespace milepost::eskf {
namespace {

using namespace milepost::eskf::testing;
using Eigen::Vector3d;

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
  ASSERT_TRUE(output_message(f, &out));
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
  ASSERT_TRUE(output_message(f, &out));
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
  ASSERT_TRUE(output_message(f, &out));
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
  for (size_t i = 1; i < 50; ++i) ASSERT_TRUE(on_message(f, s.events[i].imu));
  const NominalState before = f.state();
  const TimeNs t = f.time();
  msg::Imu nan = s.events[50].imu;
  nan.angular_velocity().y(std::nan(""));
  EXPECT_FALSE(on_message(f, nan));
  msg::Imu inf = s.events[50].imu;
  inf.linear_acceleration().z(INFINITY);
  EXPECT_FALSE(on_message(f, inf));
  EXPECT_FALSE(on_message(f, s.events[49].imu));  // duplicate stamp
  EXPECT_FALSE(on_message(f, s.events[30].imu));  // older
  EXPECT_EQ(f.counters().imu_rejected_invalid, 2u);
  EXPECT_EQ(f.counters().imu_rejected_duplicate, 1u);
  EXPECT_EQ(f.counters().imu_rejected_out_of_order, 1u);
  EXPECT_EQ(f.time(), t);
  EXPECT_EQ(f.state().p, before.p);
  EXPECT_TRUE(on_message(f, s.events[50].imu));
  EXPECT_GT(f.time(), t);
}

TEST(Eskf, BadLidarPoseIsRejectedAndCounted) {
  const sim::DriveLog log = drive(2.0);
  const sim::ImuSpec imu;
  Eskf f(config_for(imu));
  const Stream s = make_stream(log, imu, 10, 0.0, 0.0);
  start_at_truth(f, log, s.imu.front());
  for (size_t i = 0; i < 60; ++i) {
    if (s.events[i].is_imu) on_message(f, s.events[i].imu);
  }
  msg::LidarPose good;
  for (const Event& e : s.events) {
    if (!e.is_imu && from_msg_time(e.pose.header().stamp()) < f.time()) good = e.pose;
  }
  msg::LidarPose nan = good;
  nan.pose().position().x(std::nan(""));
  EXPECT_FALSE(on_message(f, nan));
  msg::LidarPose bad_q = good;
  bad_q.pose().orientation().w(3.0);
  EXPECT_FALSE(on_message(f, bad_q));
  msg::LidarPose lost = good;
  lost.status(msg::STATUS_LOST);
  EXPECT_FALSE(on_message(f, lost));
  msg::LidarPose far_future = good;
  far_future.header().stamp(to_msg_time(f.time() + from_seconds(2.0)));
  EXPECT_FALSE(on_message(f, far_future));
  EXPECT_TRUE(on_message(f, good));
  EXPECT_FALSE(on_message(f, good));  // the same stamp again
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
  for (size_t i = 1; i < 100; ++i) on_message(f, s.events[i].imu);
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
  for (size_t i = 1; i < 100; ++i) on_message(f, s.events[i].imu);
  on_message(f, s.events[110].imu);  // 0.11 s: a gap, still propagated
  EXPECT_EQ(f.counters().imu_gaps, 1u);
  EXPECT_TRUE(f.started());
  on_message(f, s.events[300].imu);  // 1.9 s: beyond imu.reset_gap_s
  EXPECT_EQ(f.counters().resets, 1u);
  EXPECT_FALSE(f.started());
  EXPECT_EQ(f.status().reason, msg::REASON_NOT_INITIALIZED);
}

}  // namespace
}  // namespace milepost::eskf
