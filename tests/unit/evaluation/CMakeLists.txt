# tests of milepost_evaluation
milepost_gtest(milepost_evaluation_test
  SOURCES chi_square_test.cpp truth_test.cpp clip_metrics_test.cpp
  LIBS milepost_evaluation)
milepost_gtest(milepost_eval_cli_test
  SOURCES eval_cli_test.cpp recording_input_test.cpp
  LIBS milepost_evaluation milepost_record milepost_mcap milepost_msgs milepost_core)
add_dependencies(milepost_eval_cli_test milepost-eval)
milepost_gtest(milepost_benchmark_test
  SOURCES benchmark_test.cpp
  LIBS milepost_evaluation yaml-cpp)
add_dependencies(milepost_benchmark_test milepost-benchmark)
