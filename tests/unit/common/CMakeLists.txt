milepost_gtest(milepost_core_test
  SOURCES config_test.cpp cli_test.cpp track_test.cpp text_test.cpp noise_test.cpp
  LIBS milepost_core)

# The contract against the IDL and the generated DDS types, the QoS and the serialization against
# Fast DDS's own.
milepost_gtest(milepost_node_test
  SOURCES domain_test.cpp qos_test.cpp executor_test.cpp contract_test.cpp serialization_test.cpp
  LIBS milepost_node milepost_idl)
target_include_directories(milepost_node_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration)

milepost_gtest(milepost_idl_reflection_test
  SOURCES idl_reflection_test.cpp cdr_value_test.cpp cdr_text_test.cpp
  LIBS milepost_idl)
