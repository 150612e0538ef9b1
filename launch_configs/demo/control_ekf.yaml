# The control_ekf slot of the graph: its inputs and its output topic.
publish: [/localization/output]
subscribe: [/vehicle/command, /localization/eskf]
