# milepost-eskf: every key with its default (the values of milepost::eskf::EskfConfig).
# `milepost-eskf --help` lists the allowed ranges; `--print-config` shows what a run uses.
estimate_gyro_bias: true        # gyro bias in the error state (see README, ESKF)
estimate_accel_bias: true       # accelerometer bias in the error state
history_s: 2.0                  # IMU and state history for delayed LiDAR poses, s

imu:                            # noise densities of the "tactical" grade
  gyro_noise_density: 5.0e-5    # rad/s/sqrt(Hz)
  accel_noise_density: 5.0e-3   # m/s^2/sqrt(Hz): 2.5x the grade's, for what the filter does not model
  gyro_bias_walk: 2.0e-6        # rad/s/sqrt(s)
  accel_bias_walk: 2.0e-4       # m/s^2/sqrt(s)
  gyro_bias_init_std: 2.0e-4    # rad/s
  accel_bias_init_std: 0.01     # m/s^2
  gravity: 9.80665              # m/s^2
  max_dt_s: 0.05                # longer IMU steps are counted as gaps
  reset_gap_s: 1.0              # longer IMU steps restart the filter

lidar:
  gating: true
  gate_probability: 0.9999      # chi-square, 6 dof
  ungated_updates_after_start: 5  # the first poses after a start correct the GNSS course
  covariance_frame: body        # body (right perturbation, the IDL) or world
  covariance_scale: 2.0           # on the localizer's covariance: its errors persist from scan to scan
  covariance_scale_longitudinal: 1.0  # further factors along the body's x, y and in yaw
  covariance_scale_lateral: 3.0
  covariance_scale_yaw: 1.5
  correlated_fraction: 0.5      # of every pose's along-road variance, persisting from scan to scan
  correlation_time_s: 2.0       # its time constant (0: every pose independent)
  default_xy_std_m: 0.2         # for axes the localizer leaves out
  default_z_std_m: 0.1
  default_roll_pitch_std_deg: 0.3
  default_yaw_std_deg: 0.3
  min_position_std_m: 0.005
  min_angle_std_deg: 0.005
  accept_degraded: true
  max_future_s: 0.5
  apply_delay_s: 0.0             # 0: a pose is applied on arrival; replay.yaml sets 0.05 (reproducible)
  recover_after_rejections: 5    # agreeing gate rejections in a row that widen the covariance (0: never)
  recover_spread_m: 0.3
  start_agreement_poses: 3       # confident poses in a row that agree before a GNSS start is confirmed
  start_agreement_floor_m: 0.1

bootstrap:
  utm_zone: 0                   # 0: the standard zone of the first fix
  use_lidar_pose: true
  min_course_distance_m: 5.0
  max_fix_age_s: 3.0
  default_horizontal_std_m: 2.0
  default_vertical_std_m: 4.0
  roll_pitch_std_deg: 2.0
  min_yaw_std_deg: 0.5

status:
  degraded_after_s: 0.5
  lost_after_s: 3.0
  degraded_longitudinal_std_m: 0.167   # a third of the pass/fail thresholds: OK promises 3 sigma within them
  degraded_lateral_std_m: 0.067
  lost_position_std_m: 2.0
  degraded_yaw_std_deg: 0.1
  lost_yaw_std_deg: 3.0
  reconfirm_poses: 2              # after a covariance too large: confident poses accepted before OK again

road:                           # the road as a measurement: no velocity along the body's vertical
  zero_vertical_velocity: true
  vertical_velocity_std_mps: 0.1  # per update
  rate_hz: 10.0

speed:                          # the VCU's wheel speed (/vehicle/command) as k x the forward velocity
  enabled: true
  std_mps: 0.02                 # per sample
  min_speed_mps: 1.0            # slower samples are not used (a wheel speed has no sign)
  scale: 1.0                    # k at the start: the truck's calibrated wheel-speed scale
  scale_std: 0.003              # its std dev then (tyre wear and pressure since the calibration)
  scale_walk: 1.0e-5            # random walk of k, 1/sqrt(s)
