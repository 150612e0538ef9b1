milepost_gtest(milepost_launch_test
  SOURCES launch_file_test.cpp supervisor_test.cpp
  LIBS milepost_launch)
