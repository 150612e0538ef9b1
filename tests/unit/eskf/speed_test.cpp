// The measured wheel speed in the ESKF: dead reckoning along the road without LiDAR, the scale
// learned from the LiDAR poses, late samples, and the samples it does not use.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "eskf_test_drive.hpp"

namespace milepost::eskf {
namespace {

using namespace milepost::eskf::testing;

struct Outcome {
  double along_error = 0.0;  // m, at the end, along the heading (estimate minus truth)
  double along_std = 0.0;    // m, reported
  double scale = 1.0, scale_std = 0.0;
};

// `seconds` at 25 m/s on a straight road with a 2 % grade (on a curve, the lateral error the
// heading drift builds up would turn into error along the later heading).
sim::DriveLog straight_drive(double seconds, uint64_t seed) {
  static const ArcRoad road({{3000.0, 0.0}}, 0.02, kOrigin, 0.4);
  sim::DriveSpec spec;
  spec.speed_mps = 25.0;
  spec.end_s = 20.0 + 25.0 * seconds;
  spec.seed = seed;
  return sim::simulate_drive(road, sim::TruckParams{}, spec);
}

// 10 Hz poses for `pose_until` seconds, then the IMU (and the wheel speed, when on) alone.
Outcome outage_run(double seconds, double pose_until, bool speed, double speed_scale = 1.0,
                   double speed_delay_s = 0.0, double scale_std = 0.01, uint64_t seed = 4) {
  const sim::DriveLog log = straight_drive(seconds, seed);
  const sim::ImuSpec imu;  // tactical, with biases
  EskfConfig cfg = config_for(imu);
  cfg.speed.enabled = speed;
  cfg.speed.scale_std = scale_std;
  Eskf f(cfg);
  Stream s = make_stream(log, imu, seed, 0.02, 0.06, pose_until);
  add_speeds(s, log, speed_scale, speed_delay_s);
  start_at_truth(f, log, s.imu.front());
  for (const Event& e : s.events) {
    if (e.is_imu && e.imu.header().stamp() == s.events.front().imu.header().stamp()) continue;
    feed(f, e);
  }
  const sim::TruthState truth = sim::interpolate(log.truth, f.time());
  const Eigen::Vector3d heading = f.state().R.col(0);
  const Eigen::Vector3d d = f.state().p - truth.position;
  Outcome o;
  o.along_error = d.dot(heading);
  o.along_std = std::sqrt(heading.dot(f.covariance().block<3, 3>(kP, kP) * heading));
  o.scale = f.state().k;
  o.scale_std = std::sqrt(f.covariance()(kK, kK));
  return o;
}

// 30 s without a LiDAR pose after 10 s with them: on the INS alone the error along the road
// grows with the accelerometer bias; the wheel speed (its scale taken as exact, as the
// simulator's is) holds it, and the covariance covers it. With the scale estimated, its
// uncertainty after 10 s of poses (times 750 m) is what the spread then says.
TEST(EskfSpeed, TheWheelSpeedHoldsThePositionAlongTheRoadThroughAnOutage) {
  const Outcome ins = outage_run(40.0, 10.0, false);
  const Outcome exact = outage_run(40.0, 10.0, true, 1.0, 0.0, 0.0);
  EXPECT_GT(std::abs(ins.along_error), 0.5);
  EXPECT_LT(std::abs(exact.along_error), 0.1);
  EXPECT_LT(std::abs(exact.along_error), 0.2 * std::abs(ins.along_error));
  EXPECT_LT(std::abs(exact.along_error), 3.0 * exact.along_std);
  EXPECT_LT(exact.along_std, 0.1);  // white speed noise: the spread stays small, not just large enough
  const Outcome scaled = outage_run(40.0, 10.0, true);
  EXPECT_LT(std::abs(scaled.along_error), 3.0 * scaled.along_std);
  EXPECT_LT(scaled.along_std, 0.6 * ins.along_std);
  printf("along-road error after 30 s: INS %.3f m (std %.3f), speed exact %.3f (std %.3f), scale estimated %.3f (std %.3f)\n",
         ins.along_error, ins.along_std, exact.along_error, exact.along_std, scaled.along_error, scaled.along_std);
}

// A wheel 1 % larger than nominal reads 1 % fast: 40 s of poses teach the filter the scale, and
// the outage after them then dead-reckons on the corrected speed.
TEST(EskfSpeed, TheScaleOfTheWheelSpeedIsLearnedFromTheLidarPoses) {
  const Outcome o = outage_run(70.0, 40.0, true, 1.01);
  EXPECT_NEAR(o.scale, 1.01, 0.002);
  EXPECT_LT(std::abs(o.scale - 1.01), 3.0 * o.scale_std);
  EXPECT_LT(o.scale_std, 0.003);
  // 30 s at 25 m/s with the nominal scale would be 7.5 m off.
  EXPECT_LT(std::abs(o.along_error), 0.5);
  EXPECT_LT(std::abs(o.along_error), 3.0 * o.along_std);
}

// A sample that arrives after the IMU has passed its stamp is applied at its stamp: the state is
// the one of a filter that had it in time.
TEST(EskfSpeed, ALateSpeedGivesTheStateOfAFilterFedInStampOrder) {
  const Outcome in_time = outage_run(8.0, 1e9, true, 1.0, 0.0);
  const Outcome late = outage_run(8.0, 1e9, true, 1.0, 0.035);
  EXPECT_NEAR(late.along_error, in_time.along_error, 1e-9);
  EXPECT_NEAR(late.scale, in_time.scale, 1e-12);
}

TEST(EskfSpeed, SamplesItCannotUseAreCountedAndChangeNothing) {
  const sim::DriveLog log = drive(4.0);
  const sim::ImuSpec imu;
  EskfConfig cfg = config_for(imu);
  msg::VehicleCommand c;
  c.header().stamp(to_msg_time(log.commands[10].t));
  c.measured_speed(25.0);
  {
    EskfConfig off_cfg = cfg;
    off_cfg.speed.enabled = false;
    Eskf off(off_cfg);
    EXPECT_FALSE(on_message(off, c));
  }
  cfg.speed.enabled = true;
  Eskf f(cfg);
  EXPECT_FALSE(f.on_speed(log.commands[10].t, 25.0));  // before the start
  Stream s = make_stream(log, imu, 2, 0.02, 0.06);
  start_at_truth(f, log, s.imu.front());
  const TimeNs t0 = s.imu.front().t;
  bool checked = false;
  for (const Event& e : s.events) {
    if (e.is_imu && from_msg_time(e.imu.header().stamp()) == t0) continue;
    feed(f, e);
    if (checked || !e.is_imu || to_seconds(f.time() - t0) < 2.0) continue;
    checked = true;
    const NominalState before = f.state();
    const TimeNs t = f.time() - 5'000'000;
    EXPECT_FALSE(f.on_speed(t, std::nan("")));
    EXPECT_FALSE(f.on_speed(t, 0.5));                       // under min_speed_mps
    EXPECT_FALSE(f.on_speed(f.time() - from_seconds(10.0), 25.0));  // older than the history
    EXPECT_EQ(f.state().p, before.p);
    EXPECT_EQ(f.state().v, before.v);
    EXPECT_TRUE(f.on_speed(t, 25.0));
  }
  ASSERT_TRUE(checked);
  EXPECT_EQ(f.counters().speed_rejected, 4u);
  EXPECT_EQ(f.counters().speed_accepted, 1u);
}

}  // namespace
}  // namespace milepost::eskf
