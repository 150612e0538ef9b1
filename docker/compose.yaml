# The demo graph (launch_configs/demo.yaml) as containers: one process per container, all on the
# host network and IPC namespace so DDS discovery works and shared memory is used (without a shared
# /dev/shm Fast DDS silently falls back to UDP). The sensors container first simulates the clip
# pair and builds the map into the shared volume, then replays the test drive (paced, like
# demo.yaml); the others wait for the map, then run the LiDAR localizer, the ESKF, the Control EKF
# and the recorder of their outputs.
#   docker build -f docker/Dockerfile -t milepost .
#   docker compose -f docker/compose.yaml up --abort-on-container-exit   # ends with the replay
#   docker compose -f docker/compose.yaml run --rm evaluate              # the metrics table
x-node: &node
  image: milepost:latest
  network_mode: host
  ipc: host
  environment:
    MILEPOST_DOMAIN_ID: "${MILEPOST_DOMAIN_ID:-0}"
    MILEPOST_DDS_PROFILE: /opt/milepost/docker/fastdds_profile.xml
  volumes:
    - demo-data:/data

# Runs its command once the sensors container has built this run's map (/data/ready newer than
# this container's start, so a volume left from an earlier run does not count).
x-after-map: &after_map "touch /tmp/started; while [ ! /data/ready -nt /tmp/started ]; do sleep 1; done; exec \"$$@\""

services:
  sensors:
    <<: *node
    entrypoint: [sh, -c]
    command:
      - >-
        rm -rf /data/ready /data/run.mcap /data/clip /data/map &&
        milepost-sim generate --scenario repavement_dots_to_paint_1 --seed 1 --length-m 400 --out /data/clip &&
        milepost-map build --drive /data/clip/mapping.mcap --out /data/map &&
        touch /data/ready &&
        exec milepost-replay /data/clip/test.mcap --name sensors --set start_delay_s=5
        --set pace_topic=/sensors/lidar/points --set pace_hold_s=0.05
  recorder:
    <<: *node
    entrypoint: [sh, -c, *after_map, wait-for-map]
    command: [milepost-record, --output, /data/run.mcap, /localization/lidar_pose, /localization/eskf, /localization/output]
  lidar_localizer:
    <<: *node
    entrypoint: [sh, -c, *after_map, wait-for-map]
    command: [milepost-lidar-localizer, --config, launch_configs/demo/lidar_localizer.yaml, --set, map_dir=/data/map]
  eskf:
    <<: *node
    entrypoint: [sh, -c, *after_map, wait-for-map]
    command: [milepost-eskf, --config, launch_configs/eskf.yaml, --set, lidar.apply_delay_s=0.05]
  control_ekf:
    <<: *node
    entrypoint: [sh, -c, *after_map, wait-for-map]
    command: [milepost-control-ekf, --config, launch_configs/control_ekf.yaml]
  evaluate:
    <<: *node
    profiles: [evaluate]
    entrypoint: [sh, -c]
    command:
      - >-
        milepost-eval --truth /data/clip/test.mcap --estimate /data/run.mcap --from-first-ok
        --topic /localization/lidar_pose --name lidar_pose &&
        milepost-eval --truth /data/clip/test.mcap --estimate /data/run.mcap --from-first-ok
        --topic /localization/output --name output

volumes:
  demo-data: {}
