# milepost_sim: the highway simulator (world, truck, sensors, LiDAR), a pure library;
# milepost_sim_clip: clip pairs as MCAP; milepost-sim (generate, catalog, render, export) and
# milepost-sim-sensors (the live sensors node).
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(milepost_sim STATIC
  src/scenario.cpp
  src/road.cpp
  src/cross_section.cpp
  src/world.cpp
  src/materials.cpp
  src/truck.cpp
  src/sensors.cpp
  src/lidar.cpp)
target_include_directories(milepost_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(milepost_sim PUBLIC milepost_core Eigen3::Eigen ${GeographicLib_LIBRARIES})
target_include_directories(milepost_sim PRIVATE ${GeographicLib_INCLUDE_DIRS})
milepost_warnings(milepost_sim)

add_library(milepost_sim_clip STATIC
  src/clip.cpp
  src/pictures.cpp)
target_link_libraries(milepost_sim_clip PUBLIC milepost_sim milepost_record milepost_msgs ${OpenCV_LIBS})
milepost_warnings(milepost_sim_clip)

add_executable(milepost-sim tools/sim_main.cpp)
target_link_libraries(milepost-sim PRIVATE milepost_sim_clip)
milepost_warnings(milepost-sim)

add_executable(milepost-sim-sensors node/sim_sensors_main.cpp)
target_link_libraries(milepost-sim-sensors PRIVATE milepost_sim_clip milepost_node)
milepost_warnings(milepost-sim-sensors)

set(MILEPOST_SCENARIOS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/scenarios CACHE INTERNAL "")
target_compile_definitions(milepost_sim_clip PUBLIC MILEPOST_SCENARIOS_DIR="${MILEPOST_SCENARIOS_DIR}")

# The simulator's version for clip caches (milepost-benchmark): a hash of what makes a clip (its
# sources and headers, the core's noise model and pose track it draws and interpolates with, the
# scenarios).
file(GLOB_RECURSE MILEPOST_SIM_VERSION_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/*.hpp ${CMAKE_CURRENT_SOURCE_DIR}/include/*.hpp
  ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.yaml)
list(APPEND MILEPOST_SIM_VERSION_SOURCES
  ${CMAKE_SOURCE_DIR}/components/common/include/milepost/common/noise.hpp
  ${CMAKE_SOURCE_DIR}/components/common/include/milepost/common/track.hpp)
list(SORT MILEPOST_SIM_VERSION_SOURCES)
set(MILEPOST_SIM_VERSION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/milepost/sim/version.hpp)
string(REPLACE ";" "\n" MILEPOST_SIM_VERSION_LIST "${MILEPOST_SIM_VERSION_SOURCES}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/version_sources.txt "${MILEPOST_SIM_VERSION_LIST}\n")
add_custom_command(OUTPUT ${MILEPOST_SIM_VERSION_HEADER}
  COMMAND ${CMAKE_COMMAND} -DLIST=${CMAKE_CURRENT_BINARY_DIR}/version_sources.txt -DOUT=${MILEPOST_SIM_VERSION_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  DEPENDS ${MILEPOST_SIM_VERSION_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/version_sources.txt ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  COMMENT "simulator version" VERBATIM)
add_custom_target(milepost_sim_version DEPENDS ${MILEPOST_SIM_VERSION_HEADER})
add_library(milepost_sim_version_header INTERFACE)
target_include_directories(milepost_sim_version_header INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(milepost_sim_version_header milepost_sim_version)
