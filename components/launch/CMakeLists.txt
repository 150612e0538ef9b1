# milepost_launch: launch-file model, parser and process supervisor; milepost-launch.
add_library(milepost_launch STATIC
  src/launch_file.cpp
  src/supervisor.cpp)
target_include_directories(milepost_launch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(milepost_launch PUBLIC milepost_core yaml-cpp Threads::Threads)
milepost_warnings(milepost_launch)

add_executable(milepost-launch tools/launch_main.cpp)
target_link_libraries(milepost-launch PRIVATE milepost_launch)
milepost_warnings(milepost-launch)
