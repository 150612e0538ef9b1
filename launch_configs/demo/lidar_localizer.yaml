# The LiDAR localizer of the demo graph (milepost-lidar-localizer --help lists every key). The map
# directory is set by demo.yaml; the prior comes from the ESKF, which starts from GNSS, so the first
# scans run the wide search.
prior_source: eskf
startup_map_wait_s: 10.0
