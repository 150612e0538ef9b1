milepost_gtest(milepost_mapping_test
  SOURCES ndt_voxel_test.cpp intensity_cell_test.cpp tile_format_test.cpp map_builder_test.cpp manifest_test.cpp
    tile_cache_test.cpp drive_map_test.cpp
  LIBS milepost_mapping milepost_mcap milepost_msgs milepost_common)
milepost_gtest(milepost_map_cli_test
  SOURCES map_cli_test.cpp
  LIBS milepost_mapping milepost_mcap milepost_msgs milepost_common)
add_dependencies(milepost_map_cli_test milepost-map)
