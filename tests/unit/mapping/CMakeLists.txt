milepost_gtest(milepost_mapping_test
  SOURCES ndt_voxel_test.cpp intensity_cell_test.cpp tile_format_test.cpp map_builder_test.cpp manifest_test.cpp
    tile_cache_test.cpp drive_map_test.cpp tile_lookup_test.cpp drive_merge_test.cpp
  LIBS milepost_mapping milepost_mcap milepost_msgs milepost_core)
milepost_gtest(milepost_map_cli_test
  SOURCES map_cli_test.cpp
  LIBS milepost_mapping milepost_mcap milepost_msgs milepost_core)
add_dependencies(milepost_map_cli_test milepost-map)
milepost_gtest(milepost_point_cloud_file_test
  SOURCES point_cloud_file_test.cpp point_cloud_import_test.cpp
  LIBS milepost_mapping milepost_core)
milepost_gtest(milepost_map_import_cli_test
  SOURCES map_import_cli_test.cpp
  LIBS milepost_mapping milepost_core)
add_dependencies(milepost_map_import_cli_test milepost-map)
# The agreement test against PCL's VoxelGridCovariance; PCL only here (its headers are slow to build).
find_package(PCL 1.10 QUIET COMPONENTS common filters io)
if(PCL_FOUND)
  milepost_gtest(milepost_ndt_pcl_agreement_test
    SOURCES ndt_pcl_agreement_test.cpp
    LIBS milepost_mapping milepost_core ${PCL_LIBRARIES})
  target_include_directories(milepost_ndt_pcl_agreement_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(milepost_ndt_pcl_agreement_test PRIVATE ${PCL_DEFINITIONS})
  add_dependencies(milepost_ndt_pcl_agreement_test milepost-map)
else()
  message(WARNING "PCL (common, filters, io) not found: milepost_ndt_pcl_agreement_test is not built")
endif()
