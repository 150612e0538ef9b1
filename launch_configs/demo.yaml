# The demo graph: a sensors process and the three localization processes, each its own DDS
# participant, exchanging the topics of the contract; `monitor` shows the rates for 10 s and is
# required, so the graph ends with it (exit 1 if a topic ran below its floor).
stop_timeout_s: 5
processes:
  - name: sensors
    executable: milepost-demo-node
    args: [--name, sensors]
    config: demo/sensors.yaml
    restart: on-failure
    max_restarts: 2
  - name: lidar_localizer
    executable: milepost-demo-node
    args: [--name, lidar_localizer]
    config: demo/lidar_localizer.yaml
    restart: on-failure
    max_restarts: 2
  - name: eskf
    executable: milepost-demo-node
    args: [--name, eskf]
    config: demo/eskf.yaml
    restart: on-failure
    max_restarts: 2
  - name: control_ekf
    executable: milepost-demo-node
    args: [--name, control_ekf]
    config: demo/control_ekf.yaml
    restart: on-failure
    max_restarts: 2
  - name: monitor
    executable: milepost-topic
    args: [hz, /sensors/lidar/points, /sensors/imu, /sensors/gnss, /vehicle/command,
           /ground_truth/pose, /localization/lidar_pose, /localization/eskf,
           /localization/output, /diagnostics, --duration, "10", --period, "2", --min-rate, "0.5"]
    start_delay_s: 1
    required: true
