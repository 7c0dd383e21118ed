lotus_add_gtest(lotus_eval_tests SOURCES compare_test.cc metrics_test.cc DEPS lotus_eval GTest::gtest_main LABELS unit)
lotus_add_gtest(lotus_report_tests SOURCES report_test.cc report_parts_test.cc report_image_test.cc
  DEPS lotus_eval GIF::GIF GTest::gtest_main LABELS unit)
lotus_add_gtest(lotus_report_integration_tests SOURCES report_cli_test.cc
  DEPS lotus_eval GTest::gtest_main LABELS integration)
