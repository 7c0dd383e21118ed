lotus_add_gtest(lotus_skills_tests
  SOURCES discovery_metrics_test.cc incremental_clustering_test.cc kmeans_test.cc silhouette_test.cc
          skill_discovery_test.cc skill_library_test.cc spectral_clustering_test.cc temporal_segmentation_test.cc
  DEPS lotus_skills hdf5::hdf5_cpp hdf5::hdf5 GTest::gtest_main
  LABELS unit)
lotus_add_gtest(lotus_skills_cli_tests
  SOURCES cmd_discover_test.cc
  DEPS lotus_skills GTest::gtest_main
  LABELS integration)
