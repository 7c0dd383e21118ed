# Sim tests. sim_test_main.cc fails any test during which MuJoCo warns.
add_library(lotus_sim_test_main STATIC sim_test_main.cc)
target_link_libraries(lotus_sim_test_main PUBLIC lotus_sim GTest::gtest)

lotus_add_gtest(lotus_sim_unit_tests
  SOURCES env_test.cc image_io_test.cc physics_test.cc predicates_test.cc render_test.cc vector_env_test.cc
  DEPS lotus_sim lotus_sim_test_main
  LABELS unit)
lotus_add_gtest(lotus_sim_conformance_tests
  SOURCES suite_test.cc expert_test.cc
  DEPS lotus_sim lotus_sim_test_main
  LABELS unit)
lotus_add_gtest(lotus_sim_integration_tests
  SOURCES datagen_test.cc cli_sim_test.cc
  DEPS lotus_sim lotus_sim_test_main
  LABELS integration
  TIMEOUT 900)
