lotus_add_gtest(lotus_features_tests
  SOURCES feature_extractor_test.cc torchscript_extractor_test.cc
  DEPS lotus_features lotus_data GTest::gtest_main
  LABELS unit)
