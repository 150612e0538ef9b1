# The lidar_localizer slot of the graph: its inputs and its output topic.
publish: [/localization/lidar_pose]
subscribe: [/sensors/lidar/points, /localization/eskf]
