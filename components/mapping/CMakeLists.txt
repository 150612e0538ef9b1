# milepost_mapping: NDT and intensity map tiles (statistics, tile grid, on-disk format) and the
# builder that distributes world points into tiles. A pure library: no DDS.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(MILEPOST_MAPPING_ZSTD IMPORTED_TARGET libzstd)
endif()
if(TARGET PkgConfig::MILEPOST_MAPPING_ZSTD)
  set(MILEPOST_MAPPING_ZSTD_LIBS PkgConfig::MILEPOST_MAPPING_ZSTD)
else()
  find_library(MILEPOST_MAPPING_ZSTD_LIBRARY zstd REQUIRED)
  set(MILEPOST_MAPPING_ZSTD_LIBS ${MILEPOST_MAPPING_ZSTD_LIBRARY})
endif()

add_library(milepost_mapping STATIC
  src/ndt_voxel.cpp
  src/intensity_cell.cpp
  src/tile.cpp
  src/tile_format.cpp
  src/map_builder.cpp
  src/manifest.cpp
  src/tile_cache.cpp
  src/drive_map.cpp
  src/point_cloud_file.cpp
  src/lzf.cpp
  src/point_cloud_import.cpp
  src/map_diff.cpp)
target_include_directories(milepost_mapping PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(milepost_mapping
  PUBLIC Eigen3::Eigen milepost_core
  PRIVATE milepost_mcap milepost_msgs yaml-cpp ${MILEPOST_MAPPING_ZSTD_LIBS})
milepost_warnings(milepost_mapping)

# milepost-map: build maps from drives, summarize and verify them, draw their layers.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(milepost-map tools/map_main.cpp tools/map_render.cpp)
target_link_libraries(milepost-map PRIVATE milepost_mapping milepost_mcap milepost_msgs milepost_core ${OpenCV_LIBS})
target_include_directories(milepost-map SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
milepost_warnings(milepost-map)
