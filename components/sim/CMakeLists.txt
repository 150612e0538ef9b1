# milepost_sim: the highway simulator (world, truck, sensors, LiDAR), a pure library;
# milepost_sim_clip: clip pairs as MCAP; milepost-sim (generate, catalog, render, export) and
# milepost-sim-sensors (the live sensors node).
find_package(Eigen3 REQUIRED NO_MODULE)
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(milepost_sim STATIC
  src/scenario.cpp
  src/road.cpp
  src/world.cpp
  src/materials.cpp
  src/truck.cpp
  src/sensors.cpp
  src/lidar.cpp)
target_include_directories(milepost_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(milepost_sim PUBLIC milepost_common Eigen3::Eigen ${GeographicLib_LIBRARIES})
target_include_directories(milepost_sim PRIVATE ${GeographicLib_INCLUDE_DIRS})
milepost_warnings(milepost_sim)

add_library(milepost_sim_clip STATIC
  src/clip.cpp
  src/pictures.cpp)
target_link_libraries(milepost_sim_clip PUBLIC milepost_sim milepost_record milepost_msgs ${OpenCV_LIBS})
milepost_warnings(milepost_sim_clip)

add_executable(milepost-sim node/sim_main.cpp)
target_link_libraries(milepost-sim PRIVATE milepost_sim_clip)
milepost_warnings(milepost-sim)

add_executable(milepost-sim-sensors node/sim_sensors_main.cpp)
target_link_libraries(milepost-sim-sensors PRIVATE milepost_sim_clip)
milepost_warnings(milepost-sim-sensors)

set(MILEPOST_SCENARIOS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/scenarios CACHE INTERNAL "")
target_compile_definitions(milepost_sim_clip PUBLIC MILEPOST_SCENARIOS_DIR="${MILEPOST_SCENARIOS_DIR}")
