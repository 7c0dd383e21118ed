lotus_add_library(serve
  SOURCES policy_backend.cc protocol.cc server.cc
  DEPS lotus_core lotus_lifelong
  PRIVATE_DEPS lotus_websocketpp lotus_msgpack)
