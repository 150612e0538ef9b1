# tests of milepost_control_ekf
