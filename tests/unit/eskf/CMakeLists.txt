# tests of milepost_eskf
milepost_gtest(milepost_eskf_test
  SOURCES error_state_test.cpp eskf_test.cpp bootstrap_test.cpp config_test.cpp
  LIBS milepost_eskf milepost_sim)
