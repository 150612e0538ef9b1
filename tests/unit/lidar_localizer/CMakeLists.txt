milepost_gtest(milepost_lidar_localizer_test
  SOURCES pose_scoring_test.cpp localizer_test.cpp preprocessing_test.cpp posterior_test.cpp refinement_test.cpp
    worker_pool_test.cpp
  LIBS milepost_lidar_localizer milepost_mapping milepost_core)
# Two real HDL-32E scans (fast_gicp's test pair, under /work/shared/data/real); skipped without them.
milepost_gtest(milepost_lidar_localizer_real_scan_test
  SOURCES real_scan_test.cpp
  LIBS milepost_lidar_localizer_io milepost_mapping milepost_core)
# milepost-localize --scan through the executable, on a map made with milepost-map import.
milepost_gtest(milepost_localize_cli_test
  SOURCES localize_cli_test.cpp
  LIBS milepost_lidar_localizer milepost_mapping milepost_core)
add_dependencies(milepost_localize_cli_test milepost-localize milepost-map)
# The categories of the paper on simulated clip pairs (milepost-sim, milepost-map), each mode.
milepost_gtest(milepost_lidar_localizer_clip_test
  SOURCES clip_categories_test.cpp
  LIBS milepost_lidar_localizer_io milepost_mapping milepost_core
  PROPERTIES TIMEOUT 300)
add_dependencies(milepost_lidar_localizer_clip_test milepost-sim milepost-map)
