lotus_add_library(eval
  SOURCES metrics.cc
  DEPS lotus_core)
