lotus_add_library(data
  SOURCES array.cc dataset.cc hdf5_memory.cc hdf5_probe.cc hdf5_util.cc inspect.cc
  DEPS lotus_core
  PRIVATE_DEPS hdf5::hdf5_cpp hdf5::hdf5)
