add_library(milepost_mcap_test_support STATIC test_support.cpp)
target_link_libraries(milepost_mcap_test_support PUBLIC milepost_mcap)
target_include_directories(milepost_mcap_test_support PUBLIC ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(milepost_mcap_test_support PRIVATE MILEPOST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
milepost_warnings(milepost_mcap_test_support)

milepost_gtest(milepost_mcap_test
  SOURCES codec_test.cpp conformance_test.cpp round_trip_test.cpp corruption_test.cpp recover_test.cpp
          rosbag2_test.cpp
  LIBS milepost_mcap milepost_mcap_test_support yaml-cpp)

milepost_gtest(milepost_mcap_cli_test
  SOURCES cli_test.cpp
  LIBS milepost_mcap milepost_mcap_test_support)
add_dependencies(milepost_mcap_cli_test milepost-mcap)
