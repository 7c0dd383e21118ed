lotus_add_gtest(lotus_policy_tests
  SOURCES policy_test_main.cc language_test.cc networks_test.cc skill_stack_test.cc demo_store_test.cc training_test.cc
  DEPS lotus_policy lotus_core
  LABELS unit)
lotus_add_gtest(lotus_policy_closed_loop_tests
  SOURCES policy_test_main.cc closed_loop_test.cc
  DEPS lotus_policy lotus_sim lotus_core
  LABELS integration
  TIMEOUT 300)
lotus_add_gtest(lotus_policy_command_tests
  SOURCES policy_test_main.cc commands_test.cc
  DEPS lotus_policy lotus_data lotus_core
  LABELS integration)
