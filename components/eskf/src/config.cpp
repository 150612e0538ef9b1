#include "milepost/eskf/config.hpp"

#include <algorithm>

namespace milepost::eskf {

void ImuNoiseConfig::describe(config::Schema<ImuNoiseConfig>& s) {
  using C = ImuNoiseConfig;
  s.field("gyro_noise_density", &C::gyro_noise_density, "gyro white noise, rad/s/sqrt(Hz)").range(1e-9, 1.0);
  s.field("accel_noise_density", &C::accel_noise_density, "accelerometer white noise, m/s^2/sqrt(Hz)").range(1e-9, 10.0);
  s.field("gyro_bias_walk", &C::gyro_bias_walk, "gyro bias random walk, rad/s/sqrt(s)").range(0.0, 1.0);
  s.field("accel_bias_walk", &C::accel_bias_walk, "accelerometer bias random walk, m/s^2/sqrt(s)").range(0.0, 10.0);
  s.field("gyro_bias_init_std", &C::gyro_bias_init_std, "initial gyro bias std dev, rad/s").range(0.0, 1.0);
  s.field("accel_bias_init_std", &C::accel_bias_init_std, "initial accelerometer bias std dev, m/s^2").range(0.0, 10.0);
  s.field("gravity", &C::gravity, "gravity magnitude, m/s^2").range(9.7, 9.9);
  s.field("max_dt_s", &C::max_dt_s, "longer IMU steps are counted as gaps, s").range(0.001, 1.0);
  s.field("reset_gap_s", &C::reset_gap_s, "longer IMU steps reset the filter, s").range(0.01, 60.0);
  s.rule([](const C& c) -> std::string {
    return c.reset_gap_s > c.max_dt_s ? "" : "imu.reset_gap_s must exceed imu.max_dt_s";
  });
}

void LidarUpdateConfig::describe(config::Schema<LidarUpdateConfig>& s) {
  using C = LidarUpdateConfig;
  s.field("gating", &C::gating, "reject poses whose innovation fails the chi-square gate");
  s.field("gate_probability", &C::gate_probability, "chi-square probability of the gate (6 dof)").range(0.5, 0.999999);
  s.field("covariance_frame", &C::covariance_frame, "frame of the position covariance").one_of({"body", "world"});
  s.field("covariance_scale", &C::covariance_scale, "factor on the localizer's covariance").range(0.01, 1000.0);
  s.field("covariance_scale_longitudinal", &C::covariance_scale_longitudinal,
          "further factor on the variance along the body's x").range(0.01, 1000.0);
  s.field("covariance_scale_lateral", &C::covariance_scale_lateral, "further factor on the variance along the body's y")
      .range(0.01, 1000.0);
  s.field("covariance_scale_yaw", &C::covariance_scale_yaw, "further factor on the yaw variance").range(0.01, 1000.0);
  s.field("correlated_fraction", &C::correlated_fraction,
          "share of a pose's along-road variance that persists from scan to scan (0: poses independent)")
      .range(0.0, 0.95);
  s.field("correlation_time_s", &C::correlation_time_s, "time constant of that persistent error, s (0: off)")
      .range(0.0, 60.0);
  s.field("default_xy_std_m", &C::default_xy_std_m, "x/y std dev when the pose lacks it, m").range(0.001, 100.0);
  s.field("default_z_std_m", &C::default_z_std_m, "z std dev when the pose lacks it, m").range(0.001, 100.0);
  s.field("default_roll_pitch_std_deg", &C::default_roll_pitch_std_deg, "roll/pitch std dev when the pose lacks it, deg").range(0.001, 90.0);
  s.field("default_yaw_std_deg", &C::default_yaw_std_deg, "yaw std dev when the pose lacks it, deg").range(0.001, 90.0);
  s.field("min_position_std_m", &C::min_position_std_m, "floor on the position std dev, m").range(0.0, 10.0);
  s.field("min_angle_std_deg", &C::min_angle_std_deg, "floor on the attitude std dev, deg").range(0.0, 10.0);
  s.field("ungated_updates_after_start", &C::ungated_updates_after_start, "LiDAR poses accepted without the gate after a start").range(0, 1000);
  s.field("accept_degraded", &C::accept_degraded, "use poses the localizer marks DEGRADED");
  s.field("max_future_s", &C::max_future_s, "how far a pose may lead the newest IMU sample, s").range(0.0, 10.0);
  s.field("recover_after_rejections", &C::recover_after_rejections,
          "gate rejections in a row (agreeing) after which the filter widens its covariance and stops gating (0: never)")
      .range(0, 1000);
  s.field("recover_spread_m", &C::recover_spread_m, "how closely those rejected innovations must agree, m").range(0.01, 100.0);
  s.field("start_agreement_poses", &C::start_agreement_poses,
          "confident poses in a row that must agree to confirm a start from the GNSS course (1: the first confirms)")
      .range(1, 50);
  s.field("start_agreement_floor_m", &C::start_agreement_floor_m,
          "offsets of those poses this close agree whatever their covariance, m")
      .range(0.0, 10.0);
  s.field("apply_delay_s", &C::apply_delay_s,
          "apply a pose with the IMU sample at its stamp plus this, s (0: on arrival; for reproducible replays)")
      .range(0.0, 1.0);
}

void BootstrapConfig::describe(config::Schema<BootstrapConfig>& s) {
  using C = BootstrapConfig;
  s.field("utm_zone", &C::utm_zone, "UTM zone of the world frame (0: the standard zone of the first fix)").range(0, 60);
  s.field("use_lidar_pose", &C::use_lidar_pose, "start from a LiDAR pose when one arrives first");
  s.field("min_course_distance_m", &C::min_course_distance_m, "GNSS displacement for a course, m").range(0.1, 1000.0);
  s.field("max_fix_age_s", &C::max_fix_age_s, "oldest fix or pose combined at the start, s").range(0.1, 60.0);
  s.field("default_horizontal_std_m", &C::default_horizontal_std_m, "fix horizontal std dev when it has none, m").range(0.01, 100.0);
  s.field("default_vertical_std_m", &C::default_vertical_std_m, "fix vertical std dev when it has none, m").range(0.01, 100.0);
  s.field("roll_pitch_std_deg", &C::roll_pitch_std_deg, "std dev of roll/pitch levelled from the accelerometer, deg").range(0.01, 45.0);
  s.field("min_yaw_std_deg", &C::min_yaw_std_deg, "floor on the std dev of the GNSS course, deg").range(0.01, 90.0);
}

void StatusConfig::describe(config::Schema<StatusConfig>& s) {
  using C = StatusConfig;
  s.field("degraded_after_s", &C::degraded_after_s, "DEGRADED after this long without an accepted LiDAR pose, s").range(0.01, 3600.0);
  s.field("lost_after_s", &C::lost_after_s, "LOST after this long without an accepted LiDAR pose, s").range(0.01, 3600.0);
  s.field("degraded_longitudinal_std_m", &C::degraded_longitudinal_std_m, "DEGRADED above this std dev along the heading, m")
      .range(0.001, 1000.0);
  s.field("degraded_lateral_std_m", &C::degraded_lateral_std_m, "DEGRADED above this std dev across the heading, m")
      .range(0.001, 1000.0);
  s.field("lost_position_std_m", &C::lost_position_std_m, "LOST above this horizontal std dev, m").range(0.001, 1000.0);
  s.field("degraded_yaw_std_deg", &C::degraded_yaw_std_deg, "DEGRADED above this yaw std dev, deg").range(0.001, 180.0);
  s.field("lost_yaw_std_deg", &C::lost_yaw_std_deg, "LOST above this yaw std dev, deg").range(0.001, 180.0);
  s.field("reconfirm_poses", &C::reconfirm_poses,
          "after a covariance too large, confident LiDAR poses accepted before OK again (0: at once)").range(0, 100);
  s.rule([](const C& c) -> std::string {
    if (c.lost_after_s <= c.degraded_after_s) return "status.lost_after_s must exceed status.degraded_after_s";
    if (c.lost_position_std_m <= std::max(c.degraded_longitudinal_std_m, c.degraded_lateral_std_m)) {
      return "status.lost_position_std_m must exceed status.degraded_longitudinal_std_m and degraded_lateral_std_m";
    }
    if (c.lost_yaw_std_deg <= c.degraded_yaw_std_deg) return "status.lost_yaw_std_deg must exceed status.degraded_yaw_std_deg";
    return "";
  });
}

void RoadConstraintConfig::describe(config::Schema<RoadConstraintConfig>& s) {
  using C = RoadConstraintConfig;
  s.field("zero_vertical_velocity", &C::zero_vertical_velocity, "take the velocity along the body's z as zero (a measurement)");
  s.field("vertical_velocity_std_mps", &C::vertical_velocity_std_mps, "its noise per update, m/s").range(0.001, 10.0);
  s.field("rate_hz", &C::rate_hz, "its updates per second").range(0.1, 1000.0);
}

void SpeedConfig::describe(config::Schema<SpeedConfig>& s) {
  using C = SpeedConfig;
  s.field("enabled", &C::enabled, "use the measured speed of /vehicle/command");
  s.field("std_mps", &C::std_mps, "its noise per sample, m/s").range(0.001, 10.0);
  s.field("min_speed_mps", &C::min_speed_mps, "slower samples are not used, m/s").range(0.0, 100.0);
  s.field("scale", &C::scale, "wheel-speed scale at the start, measured / true speed (the truck's calibration)").range(0.5, 1.5);
  s.field("scale_std", &C::scale_std, "its std dev at the start (0: taken as exact)").range(0.0, 0.5);
  s.field("scale_walk", &C::scale_walk, "random walk of the wheel-speed scale, 1/sqrt(s)").range(0.0, 0.1);
}

void EskfConfig::describe(config::Schema<EskfConfig>& s) {
  using C = EskfConfig;
  s.field("estimate_gyro_bias", &C::estimate_gyro_bias, "gyro bias in the error state");
  s.field("estimate_accel_bias", &C::estimate_accel_bias, "accelerometer bias in the error state");
  s.field("history_s", &C::history_s, "IMU and state history for delayed LiDAR poses, s").range(0.05, 10.0);
  s.section("imu", &C::imu, "IMU noise model");
  s.section("lidar", &C::lidar, "LiDAR pose update");
  s.section("bootstrap", &C::bootstrap, "start from GNSS and the first LiDAR pose");
  s.section("status", &C::status, "OK / DEGRADED / LOST thresholds");
  s.section("road", &C::road, "the road as a measurement: no velocity along the body's vertical");
  s.section("speed", &C::speed, "the truck's measured speed as a measurement of the body's forward velocity");
}

}  // namespace milepost::eskf
