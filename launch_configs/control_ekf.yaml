# milepost-control-ekf: the Control EKF node (DESIGN.md section 4). Every key with its default;
# `milepost-control-ekf --help` lists them with their allowed ranges.
#   build/bin/milepost-control-ekf --config launch_configs/control_ekf.yaml
# The model is the simulator truck's, identified by SINDy (milepost-yaw-rate-experiment
# --write-model, or milepost-sindy on recordings); relative to this file.
model_file: ../components/control_ekf/models/sim_truck.yaml
report_period_s: 5.0
filter:
  position_sigma_m: 0.002
  speed_sigma_mps: 0.01
  heading_sigma_rad: 0.0001
  yaw_rate_sigma_radps: 0.001
  steering_noise: 0.0015
  acceleration_noise: 0.3
  position_noise: 0.02
  speed_noise: 0.02
  heading_noise: 0.0002
  yaw_rate_noise: 0.002
  acceleration_state_noise: 0.05
  initial_yaw_rate_sigma: 0.05
  initial_acceleration_sigma: 1.0
  course_min_speed_mps: 3.0
  course_sigma_rad: 0.0005
  sideslip_noise: 0.003
  initial_sideslip_sigma: 0.01
  max_step_s: 0.01
  command_timeout_s: 0.5
  reset_distance_m: 5.0
  deviation_covariance_scale: 0.06   # on the filter's own covariance in the published one
