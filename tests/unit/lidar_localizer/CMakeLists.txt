# tests of milepost_lidar_localizer
