cmake_minimum_required(VERSION 3.25)
# C is enabled because Debian's VTK config (pulled in by PCL's) probes MPI's C component.
project(milepost VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(MILEPOST_BUILD_TESTS "Build the tests" ON)
option(MILEPOST_BUILD_BENCHMARKS "Build the benchmarks" ON)

find_package(Threads REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(yaml-cpp REQUIRED)

# Warnings for our own code only (generated code is compiled without them).
function(milepost_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()

# The default Fast DDS profile; nodes read MILEPOST_DDS_PROFILE first.
set(MILEPOST_DDS_PROFILE_DEFAULT ${CMAKE_SOURCE_DIR}/docker/fastdds_profile.xml)

enable_testing()

add_subdirectory(idl)
add_subdirectory(components/common)
add_subdirectory(components/launch)
add_subdirectory(components/sim)
add_subdirectory(bridge/mcap)
add_subdirectory(bridge/mcap/dds)
add_subdirectory(components/mapping)
add_subdirectory(components/lidar_localizer)
add_subdirectory(components/eskf)
add_subdirectory(components/control_ekf)
add_subdirectory(components/evaluation)
if(MILEPOST_BUILD_TESTS OR MILEPOST_BUILD_BENCHMARKS)
  add_subdirectory(tests)
endif()
