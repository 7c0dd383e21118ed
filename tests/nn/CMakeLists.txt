lotus_add_gtest(lotus_nn_tests
  SOURCES nn_test_main.cc gmm_head_test.cc modules_test.cc
  DEPS lotus_nn lotus_core
  LABELS unit)
