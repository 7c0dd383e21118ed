lotus_add_gtest(lotus_lifelong_tests SOURCES plan_test.cc replay_buffer_test.cc run_state_test.cc DEPS lotus_lifelong GTest::gtest_main LABELS unit)
