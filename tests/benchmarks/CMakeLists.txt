add_executable(milepost-bench-transport bench_transport_main.cpp)
target_link_libraries(milepost-bench-transport PRIVATE milepost_node)
milepost_warnings(milepost-bench-transport)

add_executable(milepost-bench-recorder bench_recorder_main.cpp)
target_link_libraries(milepost-bench-recorder PRIVATE milepost_node milepost_mcap)
milepost_warnings(milepost-bench-recorder)
add_dependencies(milepost-bench-recorder milepost-record)

add_executable(milepost-bench-sim bench_sim_main.cpp)
target_link_libraries(milepost-bench-sim PRIVATE milepost_sim_clip)
milepost_warnings(milepost-bench-sim)

add_executable(milepost-bench-localizer bench_localizer_main.cpp)
target_link_libraries(milepost-bench-localizer PRIVATE milepost_lidar_localizer_io milepost_sim_clip milepost_mapping milepost_mcap milepost_msgs milepost_core)
target_compile_definitions(milepost-bench-localizer PRIVATE MILEPOST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# PCL's NDT (Autoware's matcher) as the comparison; PCL only in this benchmark.
find_package(PCL 1.10 QUIET COMPONENTS common filters registration)
if(PCL_FOUND)
  target_link_libraries(milepost-bench-localizer PRIVATE ${PCL_LIBRARIES})
  target_include_directories(milepost-bench-localizer SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(milepost-bench-localizer PRIVATE MILEPOST_BENCH_WITH_PCL=1 ${PCL_DEFINITIONS})
else()
  target_compile_definitions(milepost-bench-localizer PRIVATE MILEPOST_BENCH_WITH_PCL=0)
  message(WARNING "PCL (common, filters, registration) not found: milepost-bench-localizer runs without PCL's NDT")
endif()
milepost_warnings(milepost-bench-localizer)
if(PCL_FOUND)
  # GCC 12 warns inside Eigen's JacobiSVD as PCL's NDT line search instantiates it (system headers).
  target_compile_options(milepost-bench-localizer PRIVATE -Wno-maybe-uninitialized)
endif()
add_executable(milepost-bench-map bench_map_main.cpp)
target_link_libraries(milepost-bench-map PRIVATE milepost_mapping milepost_sim_clip milepost_core)
milepost_warnings(milepost-bench-map)

add_executable(milepost-bench-point-cloud bench_point_cloud_main.cpp)
target_link_libraries(milepost-bench-point-cloud PRIVATE milepost_mapping milepost_core)
target_include_directories(milepost-bench-point-cloud PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/mapping)
milepost_warnings(milepost-bench-point-cloud)

add_executable(milepost-bench-eskf bench_eskf_main.cpp)
target_link_libraries(milepost-bench-eskf PRIVATE milepost_eskf milepost_sim)
target_include_directories(milepost-bench-eskf PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/eskf)
milepost_warnings(milepost-bench-eskf)

add_executable(milepost-bench-control-ekf bench_control_ekf_main.cpp)
target_link_libraries(milepost-bench-control-ekf PRIVATE milepost_control_ekf)
target_compile_definitions(milepost-bench-control-ekf PRIVATE
  MILEPOST_CONTROL_EKF_MODELS_DIR="${MILEPOST_CONTROL_EKF_MODELS_DIR}")
milepost_warnings(milepost-bench-control-ekf)

# The five processes of launch_configs/replay.yaml end to end; process_util.hpp (wait_exit, read_file) is
# header-only and free of GoogleTest.
add_executable(milepost-bench-e2e bench_e2e_main.cpp)
target_link_libraries(milepost-bench-e2e PRIVATE milepost_sim_clip milepost_mapping milepost_node)
target_include_directories(milepost-bench-e2e PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration)
target_compile_definitions(milepost-bench-e2e PRIVATE
  MILEPOST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  MILEPOST_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
milepost_warnings(milepost-bench-e2e)
add_dependencies(milepost-bench-e2e milepost-launch milepost-replay milepost-record milepost-lidar-localizer
  milepost-eskf milepost-control-ekf)
