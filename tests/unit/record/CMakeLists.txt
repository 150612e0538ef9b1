milepost_gtest(milepost_record_test
  SOURCES recording_test.cpp
  LIBS milepost_record)
