lotus_add_gtest(lotus_data_tests
  SOURCES dataset_test.cc hdf5_probe_test.cc inspect_test.cc
  DEPS lotus_data hdf5::hdf5_cpp hdf5::hdf5 GTest::gtest_main
  LABELS unit)
