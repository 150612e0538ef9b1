# Replay test graph (DESIGN.md section 1): a recorded drive through the five processes of the
# stack, each its own DDS participant: the replayer, the LiDAR localizer, the ESKF, the Control
# EKF and the recorder of their outputs. The graph ends when the replay does.
#   MILEPOST_REPLAY_INPUT=clip/test.mcap MILEPOST_REPLAY_MAP=clip/map MILEPOST_REPLAY_OUTPUT=run.mcap \
#     milepost-launch launch_configs/replay.yaml [--set replayer.rate=0.5]
# The recording then scores with milepost-eval and compares with milepost-offline's.
# Reproducible by default: the replayer holds the recording from 50 ms after each scan until that
# scan's LiDAR pose is out, and the ESKF applies each pose with the IMU sample 50 ms after its
# stamp, so the outputs are those of
#   milepost-offline ... --set eskf.lidar.apply_delay_s=0.05
# whatever the machine's speed. For timing as deployed (poses applied on arrival, scans dropped
# when the localizer falls behind): --set replayer.pace_topic= --set eskf.lidar.apply_delay_s=0
stop_timeout_s: 5
processes:
  - name: recorder
    executable: milepost-record
    args: [--output, "${env:MILEPOST_REPLAY_OUTPUT:-run.mcap}", /localization/lidar_pose, /localization/eskf,
           /localization/output]
  - name: lidar_localizer
    executable: milepost-lidar-localizer
    config: demo/lidar_localizer.yaml
    set: {map_dir: "${env:MILEPOST_REPLAY_MAP:-map}"}
  - name: eskf
    executable: milepost-eskf
    config: eskf.yaml
    set: {lidar.apply_delay_s: 0.05}
  - name: control_ekf
    executable: milepost-control-ekf
    config: control_ekf.yaml
  - name: replayer
    executable: milepost-replay
    args: ["${env:MILEPOST_REPLAY_INPUT:-test.mcap}", --name, replayer]
    # The sensors only, each once its subscriber has matched: a process that starts slowly on a
    # loaded machine still sees the first scan, as the offline runner does.
    set: {rate: "${env:MILEPOST_REPLAY_RATE:-1}", pace_topic: /sensors/lidar/points, pace_hold_s: 0.05,
          topics: [/sensors/imu, /sensors/lidar/points, /sensors/gnss, /vehicle/command], wait_for_subscribers: true,
          start_delay_s: 1}
    start_delay_s: 3
    required: true
