add_executable(milepost-test-exchange exchange_node_main.cpp)
target_link_libraries(milepost-test-exchange PRIVATE milepost_node)
milepost_warnings(milepost-test-exchange)

# Multi-process tests compare /dev/shm before and after: they run alone.
milepost_gtest(milepost_multiprocess_test
  SOURCES multiprocess_test.cpp
  LIBS milepost_core
  PROPERTIES RUN_SERIAL TRUE TIMEOUT 240)
add_dependencies(milepost_multiprocess_test milepost-test-exchange milepost-demo-node)

milepost_gtest(milepost_node_tools_test
  SOURCES node_tools_test.cpp
  LIBS milepost_node
  PROPERTIES TIMEOUT 240)
add_dependencies(milepost_node_tools_test milepost-demo-node milepost-topic)

# Timing within 5 ms needs the machine to itself.
milepost_gtest(milepost_record_replay_test
  SOURCES record_replay_test.cpp
  LIBS milepost_mcap
  PROPERTIES RUN_SERIAL TRUE TIMEOUT 240)
add_dependencies(milepost_record_replay_test milepost-demo-node milepost-record milepost-replay milepost-mcap)

# Our recordings read by the MCAP project's TypeScript reader and decoded by Foxglove's OMG IDL
# decoder (tests/js, which the test installs from the pinned lockfile when node_modules is missing).
milepost_gtest(milepost_independent_reader_test
  SOURCES independent_reader_test.cpp
  LIBS milepost_record
  PROPERTIES TIMEOUT 300)

# The whole stack over a simulated clip: milepost-offline and the five processes of
# launch_configs/replay.yaml (alone: its replay runs on recorded timing).
milepost_gtest(milepost_replay_pipeline_test
  SOURCES replay_pipeline_test.cpp
  LIBS milepost_offline milepost_sim_clip milepost_mapping milepost_mcap milepost_msgs milepost_core
  PROPERTIES RUN_SERIAL TRUE TIMEOUT 900)
# The demo clip's and the replay test's outputs against their recorded digests (golden_digests.txt).
milepost_gtest(milepost_golden_outputs_test
  SOURCES golden_outputs_test.cpp
  LIBS milepost_sim_clip milepost_mapping milepost_mcap milepost_core
  PROPERTIES TIMEOUT 900)
add_dependencies(milepost_golden_outputs_test milepost-offline)

add_dependencies(milepost_replay_pipeline_test milepost-offline milepost-launch milepost-record milepost-replay
  milepost-lidar-localizer milepost-eskf milepost-control-ekf milepost-eval)
