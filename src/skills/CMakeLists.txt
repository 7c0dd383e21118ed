lotus_add_library(skills
  SOURCES base_clustering.cc dataset_demos.cc discovery_metrics.cc feature_matrix.cc incremental_clustering.cc
          kmeans.cc silhouette.cc
          skill_discovery.cc skill_library.cc spectral_clustering.cc temporal_segmentation.cc
  DEPS lotus_core lotus_data lotus_features Eigen3::Eigen lotus_spectra
  PRIVATE_DEPS hdf5::hdf5_cpp hdf5::hdf5)
