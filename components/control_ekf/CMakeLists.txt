# milepost_control_ekf
