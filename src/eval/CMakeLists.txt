lotus_add_library(eval
  SOURCES compare.cc metrics.cc
  DEPS lotus_core)
