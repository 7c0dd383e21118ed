lotus_add_gtest(lotus_serve_tests
  SOURCES protocol_test.cc server_test.cc
  DEPS lotus_serve lotus_websocketpp GTest::gtest_main
  LABELS unit TIMEOUT 60)

# scripts/lotus_client.py against a server with the fake policy of fake_backend.h.
add_executable(lotus_serve_fake_server fake_server.cc)
target_link_libraries(lotus_serve_fake_server PRIVATE lotus_serve)
add_test(NAME ServeClient.python
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/client_test.py" $<TARGET_FILE:lotus_serve_fake_server>)
set_tests_properties(ServeClient.python PROPERTIES LABELS unit TIMEOUT 60 SKIP_RETURN_CODE 77)

# The policy side on a tiny trained run (trains one, so an integration test).
lotus_add_gtest(lotus_serve_policy_tests
  SOURCES policy_backend_test.cc
  DEPS lotus_serve lotus_websocketpp GTest::gtest_main
  LABELS integration TIMEOUT 900)
target_compile_definitions(lotus_serve_policy_tests PRIVATE LOTUS_TEST_DATA_DIR="${CMAKE_BINARY_DIR}/test-data")
