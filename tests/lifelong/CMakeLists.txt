lotus_add_gtest(lotus_lifelong_tests SOURCES algorithm_info_test.cc plan_test.cc replay_buffer_test.cc run_state_test.cc
  DEPS lotus_lifelong GTest::gtest_main LABELS unit)
lotus_add_gtest(lotus_lifelong_run_tests SOURCES driver_test.cc closed_loop_run_test.cc own_data_test.cc
  DEPS lotus_lifelong GTest::gtest_main LABELS integration TIMEOUT 900)
target_compile_definitions(lotus_lifelong_run_tests PRIVATE LOTUS_TEST_DATA_DIR="${CMAKE_BINARY_DIR}/test-data")
