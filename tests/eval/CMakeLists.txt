lotus_add_gtest(lotus_eval_tests SOURCES compare_test.cc metrics_test.cc DEPS lotus_eval GTest::gtest_main LABELS unit)
