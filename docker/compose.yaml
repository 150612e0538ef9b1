# The demo graph as containers: one process per container, all on the host network and IPC
# namespace so DDS discovery works and shared memory is used (without a shared /dev/shm Fast DDS
# silently falls back to UDP).
#   docker build -f docker/Dockerfile -t milepost .
#   docker compose -f docker/compose.yaml up
x-node: &node
  image: milepost:latest
  network_mode: host
  ipc: host
  environment:
    MILEPOST_DOMAIN_ID: "${MILEPOST_DOMAIN_ID:-0}"
    MILEPOST_DDS_PROFILE: /opt/milepost/docker/fastdds_profile.xml

services:
  sensors:
    <<: *node
    command: [milepost-sim-sensors, --name, sensors, --set, scenario=repavement_dots_to_paint_1, --set, length_m=2000]
  lidar_localizer:
    <<: *node
    command: [milepost-demo-node, --name, lidar_localizer, --config, launch_configs/demo/lidar_localizer.yaml]
  eskf:
    <<: *node
    command: [milepost-demo-node, --name, eskf, --config, launch_configs/demo/eskf.yaml]
  control_ekf:
    <<: *node
    command: [milepost-demo-node, --name, control_ekf, --config, launch_configs/demo/control_ekf.yaml]
  monitor:
    <<: *node
    command: [milepost-topic, hz, /sensors/imu, /localization/eskf, /localization/output, --period, "5"]
    depends_on: [sensors, eskf, control_ekf]
