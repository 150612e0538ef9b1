# The eskf slot of the graph: its inputs and its output topic.
publish: [/localization/eskf]
subscribe: [/sensors/imu, /sensors/gnss, /localization/lidar_pose, /vehicle/command]
