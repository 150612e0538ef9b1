milepost_gtest(milepost_common_test
  SOURCES config_test.cpp cli_test.cpp domain_test.cpp qos_test.cpp executor_test.cpp contract_test.cpp
  LIBS milepost_common)

milepost_gtest(milepost_idl_reflection_test
  SOURCES idl_reflection_test.cpp
  LIBS milepost_common)
