lotus_add_gtest(lotus_policy_tests
  SOURCES policy_test_main.cc language_test.cc networks_test.cc training_data_test.cc training_test.cc
  DEPS lotus_policy lotus_core
  LABELS unit)
