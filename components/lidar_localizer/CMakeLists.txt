# milepost_lidar_localizer: the dual-likelihood LiDAR localizer (DESIGN.md section 4): local map
# window, preprocessing, initial optimization (Ceres), pose-sampling MLE and its posterior.
find_package(Ceres REQUIRED)

add_library(milepost_lidar_localizer STATIC
  src/local_map.cpp
  src/pose_grid.cpp
  src/preprocessing.cpp
  src/initial_optimization.cpp
  src/posterior.cpp
  src/refinement.cpp
  src/localizer.cpp
  src/prefetcher.cpp
  src/tile_source.cpp
  src/worker_pool.cpp
  src/pose_scoring.cpp
  src/scoring_kernels_portable.cpp
  src/scoring_kernels_avx512.cpp)
target_include_directories(milepost_lidar_localizer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(milepost_lidar_localizer PUBLIC Eigen3::Eigen milepost_mapping Threads::Threads PRIVATE Ceres::ceres)
# The reference and the fast scoring must place points with the same rounding: no contraction of
# a * b + c into FMAs that one path would get and the other not.
target_compile_options(milepost_lidar_localizer PRIVATE -ffp-contract=off)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  # Same Eigen alignment as the other files, whose classes this one shares; GCC 12 warns about
  # the undefined upper lanes inside its own AVX-512 intrinsics headers.
  set_source_files_properties(src/scoring_kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mfma;-O3;-Wno-maybe-uninitialized"
    COMPILE_DEFINITIONS "EIGEN_MAX_ALIGN_BYTES=16;EIGEN_MAX_STATIC_ALIGN_BYTES=16")
endif()
milepost_warnings(milepost_lidar_localizer)

# Message conversions and recorded-drive evaluation (reads MCAP; kept out of the pure core).
add_library(milepost_lidar_localizer_io STATIC src/messages.cpp src/drive_evaluation.cpp src/prior_noise.cpp src/prior_history.cpp src/scan_localizer.cpp)
target_link_libraries(milepost_lidar_localizer_io PUBLIC milepost_lidar_localizer milepost_msgs milepost_core PRIVATE milepost_mcap)
milepost_warnings(milepost_lidar_localizer_io)

# milepost-localize: one scan file or a recorded drive; OpenCV draws the marginals of --plot.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(milepost-localize tools/localize_main.cpp)
target_link_libraries(milepost-localize PRIVATE milepost_lidar_localizer_io milepost_mapping milepost_core ${OpenCV_LIBS})
target_include_directories(milepost-localize SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
milepost_warnings(milepost-localize)

add_executable(milepost-lidar-localizer node/lidar_localizer_main.cpp)
target_link_libraries(milepost-lidar-localizer PRIVATE milepost_lidar_localizer_io milepost_mapping milepost_node)
milepost_warnings(milepost-lidar-localizer)
