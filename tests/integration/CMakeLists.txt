add_executable(milepost-test-exchange exchange_node_main.cpp)
target_link_libraries(milepost-test-exchange PRIVATE milepost_common)
milepost_warnings(milepost-test-exchange)

# Multi-process tests compare /dev/shm before and after: they run alone.
milepost_gtest(milepost_multiprocess_test
  SOURCES multiprocess_test.cpp
  LIBS milepost_common
  PROPERTIES RUN_SERIAL TRUE TIMEOUT 240)
add_dependencies(milepost_multiprocess_test milepost-test-exchange milepost-demo-node)

milepost_gtest(milepost_node_tools_test
  SOURCES node_tools_test.cpp
  LIBS milepost_common
  PROPERTIES TIMEOUT 240)
add_dependencies(milepost_node_tools_test milepost-demo-node milepost-topic)
