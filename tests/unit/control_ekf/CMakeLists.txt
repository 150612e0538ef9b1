# tests of milepost_control_ekf
milepost_gtest(milepost_control_ekf_test
  SOURCES truck_model_test.cpp control_ekf_test.cpp sindy_test.cpp
  LIBS milepost_control_ekf_io)
target_compile_definitions(milepost_control_ekf_test PRIVATE
  MILEPOST_CONTROL_EKF_MODELS_DIR="${MILEPOST_CONTROL_EKF_MODELS_DIR}")
add_dependencies(milepost_control_ekf_test milepost-sindy milepost-control-ekf)

milepost_gtest(milepost_control_ekf_experiment_test
  SOURCES yaw_rate_experiment_test.cpp
  LIBS milepost_control_ekf_experiment milepost_sim_clip
  PROPERTIES TIMEOUT 120)
target_compile_definitions(milepost_control_ekf_experiment_test PRIVATE
  MILEPOST_CONTROL_EKF_MODELS_DIR="${MILEPOST_CONTROL_EKF_MODELS_DIR}")

milepost_gtest(milepost_control_ekf_node_test
  SOURCES control_ekf_node_test.cpp
  LIBS milepost_control_ekf milepost_node
  PROPERTIES TIMEOUT 120)
target_include_directories(milepost_control_ekf_node_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration)
target_compile_definitions(milepost_control_ekf_node_test PRIVATE
  MILEPOST_CONTROL_EKF_BIN="$<TARGET_FILE:milepost-control-ekf>"
  MILEPOST_CONTROL_EKF_MODELS_DIR="${MILEPOST_CONTROL_EKF_MODELS_DIR}")
add_dependencies(milepost_control_ekf_node_test milepost-control-ekf)
