lotus_add_gtest(lotus_cli_tests SOURCES cli_test.cc DEPS GTest::gtest_main LABELS integration)
lotus_add_gtest(lotus_grid_tests SOURCES grid_test.cc DEPS lotus_core GTest::gtest_main LABELS integration TIMEOUT 900)
