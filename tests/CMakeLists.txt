find_package(GTest REQUIRED)
include(GoogleTest)

# milepost_gtest(NAME SOURCES ... LIBS ...): one GoogleTest executable, its tests discovered by ctest.
function(milepost_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    MILEPOST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    MILEPOST_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  milepost_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES ${ARG_PROPERTIES})
endfunction()

if(MILEPOST_BUILD_TESTS)
  add_subdirectory(unit/common)
  add_subdirectory(unit/launch)
  add_subdirectory(unit/mcap)
  add_subdirectory(unit/record)
  add_subdirectory(unit/sim)
  add_subdirectory(unit/mapping)
  add_subdirectory(integration)
endif()
if(MILEPOST_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
