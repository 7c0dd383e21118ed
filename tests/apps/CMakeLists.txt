lotus_add_gtest(lotus_cli_tests SOURCES cli_test.cc DEPS GTest::gtest_main LABELS integration)
