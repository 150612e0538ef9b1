// The ESKF's start from GNSS and its status: what confirms a start, when OK turns DEGRADED or
// LOST and what brings it back.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>

#include "eskf_test_drive.hpp"

namespace milepost::eskf {
namespace {

using namespace milepost::eskf::testing;
using Eigen::Vector3d;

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
    while (next_fix < fixes.size() && fixes[next_fix].t <= arrival) on_message(f, fix_message(fixes[next_fix++]));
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
    while (next_fix < fixes.size() && fixes[next_fix].t <= e.arrival) on_message(f, fix_message(fixes[next_fix++]));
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
      while (next_fix < fixes.size() && fixes[next_fix].t <= e.arrival) on_message(f, fix_message(fixes[next_fix++]));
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
