# milepost_lidar_localizer
