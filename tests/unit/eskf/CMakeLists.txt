# tests of milepost_eskf
milepost_gtest(milepost_eskf_test
  SOURCES error_state_test.cpp eskf_test.cpp eskf_status_test.cpp eskf_pose_covariance_test.cpp bootstrap_test.cpp config_test.cpp speed_test.cpp
  LIBS milepost_eskf milepost_sim)

# milepost-eskf as a process, fed over DDS (process_util.hpp from the integration tests).
milepost_gtest(milepost_eskf_node_test
  SOURCES eskf_node_test.cpp
  LIBS milepost_eskf milepost_sim milepost_node
  PROPERTIES TIMEOUT 120)
target_include_directories(milepost_eskf_node_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration)
add_dependencies(milepost_eskf_node_test milepost-eskf)
