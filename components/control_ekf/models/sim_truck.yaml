# Control EKF truck model (DESIGN.md section 4); milepost-sindy writes it.
format: milepost-truck-model
version: 1
min_speed_mps: 1
command_delay_s: 0
yaw_rate:    # r_dot = sum of coefficient * term, rad/s^2
  "1": 0.001987099306
  "v": -7.760272668e-05
  "r": 0.03538569064
  "a": 0.01294022836
  "steer": 1.890301503
  "r/v": 1.346882239
  "v*r": -0.0664047163
  "v*steer": 0.05938509852
  "steer/v": -12.04016412
acceleration:    # a_dot = sum of coefficient * term, m/s^3
  "1": -0.00940058146
  "v^2": -1.332026508e-05
  "a": 0.01854097058
  "a_cmd-a": 0.1338607605
  "r": -0.4768328608
  "steer": 0.1290797635
fit: {method: STLSQ, threshold: 0.02, ridge: 0.001, sg_window_s: 0.4, sg_degree: 3, command_delay_s: 0, train_samples: 31235, holdout_samples: 13389, yaw_rate_holdout_rmse: 0.00576059, yaw_rate_holdout_r2: -1.0968, acceleration_holdout_rmse: 0.0255731, acceleration_holdout_r2: 0.087367}
