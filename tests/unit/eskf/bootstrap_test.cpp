// The start: GNSS to UTM, heading from the GNSS course or from the first LiDAR poses.
#include <gtest/gtest.h>

#include <GeographicLib/UTMUPS.hpp>

#include "milepost/eskf/eskf.hpp"
#include "milepost/eskf/messages.hpp"

namespace milepost::eskf {
namespace {

using Eigen::Vector3d;

constexpr double kG = 9.80665;
// 31.25 N on the central meridian of zone 14 (99 W): easting 500000 by definition, northing
// k0 times the WGS84 meridian arc (3458691.227 m), i.e. 3457308.751 m.
constexpr double kLat = 31.25, kLon = -99.0, kNorthing = 3457308.7506;

msg::GnssFix fix_at(TimeNs t, double lat, double lon, double alt, double sigma = 1.0) {
  msg::GnssFix m;
  m.header().stamp(to_msg_time(t));
  m.fix_type(msg::GNSS_SINGLE);
  m.satellites(12);
  m.latitude(lat);
  m.longitude(lon);
  m.altitude(alt);
  m.position_covariance()[0] = m.position_covariance()[4] = sigma * sigma;
  m.position_covariance()[8] = 4.0 * sigma * sigma;
  return m;
}

// A level truck at constant velocity: the IMU reads only gravity.
void level_imu(Eskf& f, TimeNs t) { f.on_imu(t, Vector3d::Zero(), Vector3d(0.0, 0.0, kG)); }

constexpr TimeNs kSecond = 1'000'000'000;

TEST(Gnss, UtmConversionMatchesTheCentralMeridianExactly) {
  UtmPoint u;
  ASSERT_TRUE(to_utm(kLat, kLon, 0, &u));
  EXPECT_EQ(u.zone, 14);
  EXPECT_TRUE(u.north);
  EXPECT_NEAR(u.easting, 500000.0, 1e-6);
  EXPECT_NEAR(u.northing, kNorthing, 0.005);
  // Near the border the standard zone is 14; a forced zone 13 keeps the frame of the road.
  UtmPoint z14, z13;
  ASSERT_TRUE(to_utm(kLat, -101.9, 0, &z14));
  ASSERT_TRUE(to_utm(kLat, -101.9, 13, &z13));
  EXPECT_EQ(z14.zone, 14);
  EXPECT_EQ(z13.zone, 13);
  EXPECT_GT(z13.easting, 750'000.0);
  EXPECT_LT(z14.easting, 250'000.0);
  std::string err;
  EXPECT_FALSE(to_utm(89.0, 0.0, 0, &u, &err));
  EXPECT_FALSE(err.empty());
  EXPECT_FALSE(to_utm(std::nan(""), 0.0, 0, &u));
}

TEST(Bootstrap, GnssCourseGivesTheUtmPositionToTheCentimetre) {
  Eskf f;
  // 20 m west of the reference point, one second earlier: driving east at 20 m/s.
  double lat0, lon0;
  GeographicLib::UTMUPS::Reverse(14, true, 500000.0 - 20.0, kNorthing, lat0, lon0);
  for (TimeNs t = kSecond / 2; t < 2 * kSecond; t += kSecond / 100) {
    if (t == kSecond) {
      EXPECT_TRUE(on_message(f, fix_at(t, lat0, lon0, 250.0)));
    }
    level_imu(f, t);
  }
  EXPECT_FALSE(f.started());  // one fix: no course yet
  EXPECT_TRUE(on_message(f, fix_at(2 * kSecond, kLat, kLon, 250.0)));
  level_imu(f, 2 * kSecond);
  ASSERT_TRUE(f.started());
  EXPECT_EQ(f.bootstrap_source(), BootstrapSource::GnssCourse);
  EXPECT_EQ(f.utm_zone(), 14);
  msg::Pva out;
  ASSERT_TRUE(output_message(f, &out));
  EXPECT_NEAR(out.pose().position().x(), 500000.0, 0.01);
  EXPECT_NEAR(out.pose().position().y(), kNorthing, 0.01);
  EXPECT_NEAR(out.pose().position().z(), 250.0, 1e-9);
  EXPECT_NEAR(out.velocity().x(), 20.0, 1e-3);
  EXPECT_NEAR(out.velocity().y(), 0.0, 1e-3);
  EXPECT_NEAR(so3::yaw_of(f.state().R), 0.0, 1e-4);
  // Metre-level GNSS over 20 m: a 4 deg course, running but LOST until a LiDAR pose lands.
  EXPECT_EQ(out.status(), msg::STATUS_LOST);
  EXPECT_EQ(out.reason(), msg::REASON_COVARIANCE_TOO_LARGE);
  EXPECT_NEAR(std::sqrt(out.covariance()[0]), 1.0, 1e-6);
  // A later fix is ignored: GNSS only bootstraps.
  EXPECT_FALSE(on_message(f, fix_at(3 * kSecond, kLat, kLon, 250.0)));
  EXPECT_EQ(f.counters().gnss_after_start, 1u);
}

TEST(Bootstrap, StationaryGnssAloneDoesNotStart) {
  Eskf f;
  for (TimeNs t = kSecond; t <= 4 * kSecond; t += kSecond / 100) {
    if (t % kSecond == 0) on_message(f, fix_at(t, kLat, kLon, 250.0));
    level_imu(f, t);
  }
  EXPECT_FALSE(f.started());
  msg::Pva out;
  EXPECT_FALSE(output_message(f, &out));
  EXPECT_EQ(f.status().status, msg::STATUS_LOST);
  EXPECT_EQ(f.status().reason, msg::REASON_NOT_INITIALIZED);
}

TEST(Bootstrap, TwoLidarPosesGiveAttitudeAndVelocity) {
  EskfConfig cfg;
  cfg.speed.scale = 1.012;  // the truck's calibration: the start takes it with its std
  Eskf f(cfg);
  const double yaw = 0.7;
  const Eigen::Matrix3d R = so3::exp(Vector3d(0.0, 0.0, yaw));
  const Vector3d v = R * Vector3d(25.0, 0.0, 0.0);
  const Vector3d p0(620000.0, 3460000.0, 150.0);
  Matrix6d cov = Matrix6d::Identity() * 1e-4;
  for (TimeNs t = kSecond; t <= 2 * kSecond && !f.started(); t += kSecond / 100) {
    if (t == kSecond + kSecond / 2 || t == kSecond + 6 * kSecond / 10) {
      f.on_pose(t, p0 + v * to_seconds(t - kSecond), R, cov);
    }
    // The IMU sample of the same stamp arrives after the pose.
    f.on_imu(t, Vector3d::Zero(), R.transpose() * Vector3d(0.0, 0.0, kG));
  }
  ASSERT_TRUE(f.started());
  EXPECT_EQ(f.bootstrap_source(), BootstrapSource::LidarPose);
  EXPECT_EQ(f.time(), kSecond + 6 * kSecond / 10);
  EXPECT_LT((f.state().p - (p0 + v * 0.6)).norm(), 1e-6);
  EXPECT_LT((f.state().v - v).norm(), 1e-6);
  EXPECT_NEAR(so3::yaw_of(f.state().R), yaw, 1e-9);
  EXPECT_EQ(f.state().k, 1.012);
  EXPECT_NEAR(std::sqrt(f.covariance()(kK, kK)), cfg.speed.scale_std, 1e-15);
}

TEST(Bootstrap, InvalidFixesAreRejectedAndCounted) {
  Eskf f;
  msg::GnssFix none = fix_at(kSecond, kLat, kLon, 250.0);
  none.fix_type(msg::GNSS_NO_FIX);
  EXPECT_FALSE(on_message(f, none));
  EXPECT_FALSE(on_message(f, fix_at(kSecond, std::nan(""), kLon, 250.0)));
  EXPECT_FALSE(on_message(f, fix_at(kSecond, 88.0, kLon, 250.0)));
  EXPECT_FALSE(on_message(f, fix_at(kSecond, kLat, kLon, INFINITY)));
  EXPECT_EQ(f.counters().gnss_rejected_invalid, 4u);
  EXPECT_EQ(f.counters().gnss_received, 4u);
}

}  // namespace
}  // namespace milepost::eskf
