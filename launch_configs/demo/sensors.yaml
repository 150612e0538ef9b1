# Stand-in for the sensors process: synthetic sensor streams of a truck driving east at 25 m/s.
publish: [/sensors/lidar/points, /sensors/imu, /sensors/gnss, /vehicle/command, /ground_truth/pose]
subscribe: []
speed_mps: 25.0
cloud_points: 100000
