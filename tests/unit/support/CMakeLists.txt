milepost_gtest(milepost_test_support_test
  SOURCES scratch_dir_test.cpp)
