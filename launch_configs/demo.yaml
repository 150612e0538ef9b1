# The demo graph: the sensors process replays the test drive of a simulated clip pair
# (`make demo` generates it into build/demo/clip first), and the three localization slots, each
# its own DDS participant, exchange the topics of the contract; `monitor` shows the rates for
# 10 s and is required, so the graph ends with it (exit 1 if a topic ran below its floor).
# `milepost-launch launch_configs/demo.yaml --set sensors.rate=0.5` slows the replay down.
stop_timeout_s: 5
processes:
  - name: sensors
    executable: milepost-replay
    args: ["${LAUNCH_DIR}/../build/demo/clip/test.mcap", --name, sensors]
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
