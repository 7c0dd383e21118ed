lotus_add_library(features
  SOURCES builtin_extractor.cc feature_cache.cc feature_extractor.cc raw_pixels_extractor.cc torchscript_extractor.cc
  DEPS lotus_core lotus_data
  PRIVATE_DEPS torch hdf5::hdf5_cpp hdf5::hdf5)
