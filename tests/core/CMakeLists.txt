lotus_add_gtest(lotus_core_tests
  SOURCES config_test.cc files_test.cc process_test.cc rng_test.cc strings_test.cc
  DEPS lotus_core GTest::gtest_main
  LABELS unit)
