add_executable(milepost-bench-transport bench_transport_main.cpp)
target_link_libraries(milepost-bench-transport PRIVATE milepost_common)
milepost_warnings(milepost-bench-transport)

add_executable(milepost-bench-recorder bench_recorder_main.cpp)
target_link_libraries(milepost-bench-recorder PRIVATE milepost_common milepost_mcap)
milepost_warnings(milepost-bench-recorder)
add_dependencies(milepost-bench-recorder milepost-record)

add_executable(milepost-bench-sim bench_sim_main.cpp)
target_link_libraries(milepost-bench-sim PRIVATE milepost_sim_clip)
milepost_warnings(milepost-bench-sim)

add_executable(milepost-bench-localizer bench_localizer_main.cpp)
target_link_libraries(milepost-bench-localizer PRIVATE milepost_lidar_localizer_io milepost_sim_clip milepost_mapping milepost_common)
target_compile_definitions(milepost-bench-localizer PRIVATE MILEPOST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
milepost_warnings(milepost-bench-localizer)
add_executable(milepost-bench-map bench_map_main.cpp)
target_link_libraries(milepost-bench-map PRIVATE milepost_mapping milepost_sim_clip milepost_common)
milepost_warnings(milepost-bench-map)

add_executable(milepost-bench-point-cloud bench_point_cloud_main.cpp)
target_link_libraries(milepost-bench-point-cloud PRIVATE milepost_mapping milepost_common)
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
