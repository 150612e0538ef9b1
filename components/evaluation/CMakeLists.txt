# milepost_evaluation: the paper's pass/fail metrics of a localization run against ground truth
# (truth interpolation, per-frame body-frame errors, per-clip RMSE / max / fail share, NEES,
# availability), reading both from MCAP recordings. A pure library: no DDS, no threads.

add_library(milepost_evaluation STATIC
  src/truth.cpp
  src/estimate.cpp
  src/clip_metrics.cpp
  src/recording_input.cpp
  src/report.cpp
  src/benchmark.cpp)
target_include_directories(milepost_evaluation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(milepost_evaluation
  PUBLIC Eigen3::Eigen milepost_core milepost_msgs
  PRIVATE milepost_mcap yaml-cpp)
milepost_warnings(milepost_evaluation)

# The error plot of a clip (OpenCV), for milepost-eval and milepost-benchmark.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(milepost_error_plot STATIC tools/error_plot.cpp)
target_include_directories(milepost_error_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tools)
target_include_directories(milepost_error_plot SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(milepost_error_plot PUBLIC milepost_evaluation PRIVATE ${OpenCV_LIBS})
milepost_warnings(milepost_error_plot)

# milepost-eval: one clip (or several) as a table, JSON and an error plot; exit 0 pass, 1 fail,
# 2 bad input.
add_executable(milepost-eval tools/eval_main.cpp)
target_link_libraries(milepost-eval PRIVATE milepost_error_plot milepost_evaluation milepost_core)
milepost_warnings(milepost-eval)

# milepost-offline: the localizer, ESKF and Control EKF as libraries in one process over a recording.
add_library(milepost_offline STATIC src/offline_pipeline.cpp)
target_include_directories(milepost_offline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(milepost_offline
  PUBLIC milepost_lidar_localizer_io milepost_eskf milepost_control_ekf milepost_core
  PRIVATE milepost_record milepost_mcap milepost_msgs)
milepost_warnings(milepost_offline)
add_executable(milepost-offline tools/offline_main.cpp)
target_link_libraries(milepost-offline PRIVATE milepost_offline milepost_core)
milepost_warnings(milepost-offline)

# milepost-benchmark: catalog scenarios end to end (clip, map, pipeline, evaluation) with a report.
add_executable(milepost-benchmark tools/benchmark_main.cpp)
target_link_libraries(milepost-benchmark PRIVATE milepost_offline milepost_error_plot milepost_evaluation milepost_sim_clip
  milepost_mapping milepost_sim_version_header milepost_core)
milepost_warnings(milepost-benchmark)
