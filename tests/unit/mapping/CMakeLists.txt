milepost_gtest(milepost_mapping_test
  SOURCES ndt_voxel_test.cpp intensity_cell_test.cpp tile_format_test.cpp map_builder_test.cpp manifest_test.cpp
    tile_cache_test.cpp
  LIBS milepost_mapping)
