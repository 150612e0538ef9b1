cmake_minimum_required(VERSION 3.25)
# C is enabled because Debian's VTK config (pulled in by PCL's) probes MPI's C component.
project(milepost VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Release is -O2 without debug information: the same code as RelWithDebInfo, in a build tree
# of 0.15 GB instead of 3.5 GB. The debug preset keeps the symbols.
string(REPLACE "-O3" "-O2" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")
string(REPLACE "-O3" "-O2" CMAKE_C_FLAGS_RELEASE "${CMAKE_C_FLAGS_RELEASE}")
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
find_package(Eigen3 REQUIRED NO_MODULE)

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

# The layering rule (README "Layout"): Fast DDS is linked only by the node kit (milepost_node,
# milepost_msgs_dds) and what is built on it, the DDS processes. Every target below must not
# reach it through any chain of links; the configure step fails naming the chain if one does.
function(milepost_link_closure target chain out_var)
  set(found "")
  foreach(property LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(libs ${target} ${property})
    if(NOT libs)
      continue()
    endif()
    foreach(lib ${libs})
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" lib "${lib}")
      if(lib MATCHES "fastrtps|fastdds|^milepost_node$|^milepost_msgs_dds$")
        set(found "${chain} -> ${lib}")
        break()
      endif()
      if(TARGET ${lib} AND lib MATCHES "^milepost")
        milepost_link_closure(${lib} "${chain} -> ${lib}" sub)
        if(sub)
          set(found "${sub}")
          break()
        endif()
      endif()
    endforeach()
    if(found)
      break()
    endif()
  endforeach()
  set(${out_var} "${found}" PARENT_SCOPE)
endfunction()

set(MILEPOST_NO_DDS_TARGETS
  # libraries: the algorithms and everything offline
  milepost_core milepost_msgs milepost_idl milepost_mcap milepost_record milepost_launch
  milepost_sim milepost_sim_clip milepost_mapping milepost_lidar_localizer milepost_lidar_localizer_io
  milepost_eskf milepost_control_ekf milepost_control_ekf_io milepost_control_ekf_experiment
  milepost_evaluation milepost_error_plot milepost_offline
  # executables that do not speak DDS
  milepost-sim milepost-map milepost-localize milepost-mcap milepost-sindy milepost-yaw-rate-experiment
  milepost-eval milepost-offline milepost-benchmark milepost-launch)
foreach(target ${MILEPOST_NO_DDS_TARGETS})
  if(NOT TARGET ${target})
    message(FATAL_ERROR "MILEPOST_NO_DDS_TARGETS names '${target}', which is not a target")
  endif()
  milepost_link_closure(${target} ${target} chain)
  if(chain)
    message(FATAL_ERROR "${target} must not link Fast DDS, and does: ${chain}")
  endif()
endforeach()
