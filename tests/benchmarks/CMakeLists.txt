add_executable(milepost-bench-transport bench_transport_main.cpp)
target_link_libraries(milepost-bench-transport PRIVATE milepost_common)
milepost_warnings(milepost-bench-transport)
