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
