lotus_add_library(nn
  SOURCES cvae.cc gmm_head.cc image_encoder.cc mlp.cc transformer.cc
  DEPS lotus_core torch)
