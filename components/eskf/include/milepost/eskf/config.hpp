#pragma once
// Every parameter of the ESKF, with its default. The YAML loader (milepost/common/config.hpp)
// reads into these structs; launch_configs/eskf.yaml lists the same keys with the same values.
#include <string>

#include "milepost/common/config.hpp"

namespace milepost::eskf {

// IMU noise as continuous-time densities (the per-sample standard deviation at rate f is
// density * sqrt(f)). The defaults are the simulator's "tactical" grade.
struct ImuNoiseConfig {
  double gyro_noise_density = 5e-5;    // rad/s/sqrt(Hz)
  // 2.5 times the tactical grade's 2e-3: it stands for errors the filter does not model (which
  // ones is not traced yet). With the grade's value, the dead reckoning after the road's structure
  // ends grew its covariance about three times slower than its error (terrain_mow_1 seed 1: ESKF
  // NEES/dof 9.9; 2.4 with this), and 4 of the 96 catalog clips failed instead of 2.
  double accel_noise_density = 5e-3;   // m/s^2/sqrt(Hz)
  double gyro_bias_walk = 2e-6;        // rad/s/sqrt(s)
  double accel_bias_walk = 2e-4;       // m/s^2/sqrt(s)
  double gyro_bias_init_std = 2e-4;    // rad/s
  double accel_bias_init_std = 0.01;   // m/s^2
  double gravity = 9.80665;            // m/s^2, along -z of the world
  double max_dt_s = 0.05;              // a longer step between samples is counted as a gap
  double reset_gap_s = 1.0;            // a longer step resets the filter (bootstrap again)

  static void describe(config::Schema<ImuNoiseConfig>& s);
};

// How LiDAR poses enter the filter.
struct LidarUpdateConfig {
  bool gating = true;
  double gate_probability = 0.9999;    // chi-square probability of the 6-dof innovation gate
  // The first poses after a start from GNSS are not gated: the GNSS course leaves the velocity's
  // direction a few degrees off, which only LiDAR poses can correct, and a gate would refuse them.
  int ungated_updates_after_start = 5;
  // The frame of the position block of LidarPose.covariance: "body" (the IDL's right
  // perturbation at the reported pose) or "world" (x, y, z of UTM).
  std::string covariance_frame = "body";
  // Multiplies the localizer's covariance: its errors are correlated from scan to scan (lag-1
  // autocorrelation 0.1-0.7 on the catalog's clips), and an update that takes every pose as
  // independent averages them away. With a pose covariance that matches its error (NEES near 1),
  // 2 keeps the ESKF's NEES near 1 too.
  double covariance_scale = 2.0;
  // Further factors on its variances along the body's x and y and in yaw (correlations scaled
  // with them): across the road and in yaw the errors persist longest (a changed marking, the same
  // verge seen ten times a second); along the road the persistent share is the state z below.
  double covariance_scale_longitudinal = 1.0;
  double covariance_scale_lateral = 3.0;
  double covariance_scale_yaw = 1.5;
  // The share of a pose's along-road variance that persists from scan to scan, and its time
  // constant (error_state.hpp, z): that share is a Gauss-Markov state the pose measures, the rest
  // is white. 0 (either): every pose independent, as in the paper.
  double correlated_fraction = 0.5;
  double correlation_time_s = 2.0;
  // Used for an axis whose variance the localizer left out (zero, negative or not finite); its
  // correlations are dropped. The localizer's search covers x, y and yaw; z, roll and pitch
  // come from its initial optimization, which may not report a variance.
  double default_xy_std_m = 0.2;
  double default_z_std_m = 0.1;
  double default_roll_pitch_std_deg = 0.3;
  double default_yaw_std_deg = 0.3;
  // Floors, so an over-confident pose cannot collapse the covariance.
  double min_position_std_m = 0.005;
  double min_angle_std_deg = 0.005;
  bool accept_degraded = true;         // use poses the localizer marks DEGRADED
  double max_future_s = 0.5;           // a pose ahead of the newest IMU sample waits at most this
  // 0: a pose is applied when it arrives. Above 0: a pose stamped t is applied with the IMU sample
  // that reaches t + apply_delay_s (or on arrival, if later), so which outputs carry it does not
  // depend on how long the localizer took: a replay paced to this delay reproduces an offline run.
  double apply_delay_s = 0.0;
  // Recovery: after this many gate rejections in a row whose innovations agree (within
  // recover_spread_m of their mean), the filter, not the localizer, is taken to be wrong (an
  // overconfident covariance after a start from a poor GNSS course): the covariance is widened by
  // the innovation and the next poses are applied without the gate, as after a start. 0: never.
  int recover_after_rejections = 5;
  double recover_spread_m = 0.3;
  // A start from the GNSS course is confirmed by this many confident poses in a row whose offsets
  // from the filter agree (their difference within the 99 % ellipse of their covariances, or
  // within start_agreement_floor_m); until then they are held, not applied, and the filter says
  // DEGRADED. Its covariance stays the GNSS's, so the localizer keeps searching wide: the wide
  // search of one scan can settle on a wrong mode metres along the road (urban_8 seed 2: 1.8 m
  // with 0.15 m reported, status OK), several scans in a row rarely agree on one. 1: the first
  // confident pose confirms.
  int start_agreement_poses = 3;
  double start_agreement_floor_m = 0.1;

  static void describe(config::Schema<LidarUpdateConfig>& s);
};

// The start: GNSS position, heading from the first LiDAR pose or from the GNSS course.
struct BootstrapConfig {
  int utm_zone = 0;                    // 0: the standard zone of the first fix
  bool use_lidar_pose = true;          // a LiDAR pose before the start gives the whole pose
  double min_course_distance_m = 5.0;  // GNSS displacement needed for a course
  double max_fix_age_s = 3.0;          // fixes (or poses) older than this are not combined
  double default_horizontal_std_m = 2.0;  // when the fix has no covariance
  double default_vertical_std_m = 4.0;
  double roll_pitch_std_deg = 2.0;     // levelling from the accelerometer
  double min_yaw_std_deg = 0.5;

  static void describe(config::Schema<BootstrapConfig>& s);
};

// OK / DEGRADED / LOST from sensor time since the last accepted LiDAR update and from the
// covariance (along and across the heading; yaw: attitude error about z; LOST: the horizontal
// position's largest axis). The DEGRADED thresholds are a third of the benchmark's pass/fail
// thresholds (0.5 m along, 0.2 m across, 0.3 deg): OK promises that the filter's own 3-sigma
// bound lies within them.
struct StatusConfig {
  double degraded_after_s = 0.5;
  double lost_after_s = 3.0;
  double degraded_longitudinal_std_m = 0.167;
  double degraded_lateral_std_m = 0.067;
  double lost_position_std_m = 2.0;
  double degraded_yaw_std_deg = 0.1;
  double lost_yaw_std_deg = 3.0;
  // After a covariance too large for OK, OK again only once this many confident LiDAR poses have
  // been accepted since (0: at once). One confident pose after a long dead reckoning shrinks the
  // covariance below the thresholds while the INS's drift it has not seen is still in the state.
  int reconfirm_poses = 2;

  static void describe(config::Schema<StatusConfig>& s);
};

// A road vehicle does not move along its own vertical axis: the velocity along the body's z is
// zero up to suspension travel. Taken as a measurement at a fixed rate, it keeps the vertical
// velocity from drifting where nothing else observes it (a GNSS start, whose altitudes are metres
// apart, corrected by a few LiDAR heights). Its noise covers the truck's bounce and its pitch
// against the road.
struct RoadConstraintConfig {
  bool zero_vertical_velocity = true;
  double vertical_velocity_std_mps = 0.1;  // per update
  double rate_hz = 10.0;                   // updates per second

  static void describe(config::Schema<RoadConstraintConfig>& s);
};

// The truck's measured speed (the VCU's wheel speed, /vehicle/command) as k times the velocity
// along the body's x, k (the wheel's effective radius against its nominal) in the state.
struct SpeedConfig {
  bool enabled = true;
  double std_mps = 0.02;        // per sample
  double min_speed_mps = 1.0;   // slower samples are not used (the sign of a wheel speed is unknown)
  double scale = 1.0;           // k at the start: the truck's calibrated wheel-speed scale
  double scale_std = 0.003;     // its uncertainty (tyre wear and pressure since the calibration)
  double scale_walk = 1e-5;     // random walk of k, 1/sqrt(s) (load and temperature)

  static void describe(config::Schema<SpeedConfig>& s);
};

struct EskfConfig {
  bool estimate_gyro_bias = true;
  bool estimate_accel_bias = true;
  double history_s = 2.0;              // IMU and state history kept for delayed LiDAR poses
  ImuNoiseConfig imu;
  LidarUpdateConfig lidar;
  BootstrapConfig bootstrap;
  StatusConfig status;
  RoadConstraintConfig road;
  SpeedConfig speed;

  static void describe(config::Schema<EskfConfig>& s);
};

}  // namespace milepost::eskf
