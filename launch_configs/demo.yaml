# The demo graph: the sensors process replays the test drive of a simulated clip pair (`make demo`
# generates it into build/demo/clip and builds the map from its mapping drive first); the LiDAR
# localizer, the ESKF and the Control EKF each run as their own DDS participant, exactly as on the
# truck; the recorder writes their outputs to build/demo/run.mcap, which `make demo` then scores
# with milepost-eval. The graph ends when the replay does (it is required).
# Paced like replay.yaml (each scan's pose is out before the drive plays on past 50 ms after the
# scan, and the ESKF applies each pose 50 ms after its stamp), so the table is the same on a slow
# machine as on a fast one. `--set sensors.pace_topic= --set eskf.lidar.apply_delay_s=0` runs it
# as deployed; `--set sensors.rate=0.5` slows the replay down.
stop_timeout_s: 5
processes:
  - name: recorder
    executable: milepost-record
    args: [--output, "${LAUNCH_DIR}/../build/demo/run.mcap", /localization/lidar_pose, /localization/eskf,
           /localization/output]
  - name: lidar_localizer
    executable: milepost-lidar-localizer
    config: demo/lidar_localizer.yaml
    args: [--set, "map_dir=${LAUNCH_DIR}/../build/demo/map"]
    restart: on-failure
    max_restarts: 2
  - name: eskf
    executable: milepost-eskf
    config: eskf.yaml
    set: {lidar.apply_delay_s: 0.05}
    restart: on-failure
    max_restarts: 2
  - name: control_ekf
    executable: milepost-control-ekf
    config: control_ekf.yaml
    restart: on-failure
    max_restarts: 2
  - name: sensors
    executable: milepost-replay
    args: ["${LAUNCH_DIR}/../build/demo/clip/test.mcap", --name, sensors]
    set: {pace_topic: /sensors/lidar/points, pace_hold_s: 0.05}
    start_delay_s: 3
    required: true
