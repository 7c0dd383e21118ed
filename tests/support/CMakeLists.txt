add_library(lotus_test_support STATIC test_support.cc)
target_include_directories(lotus_test_support PUBLIC "${PROJECT_SOURCE_DIR}/tests")
target_compile_definitions(lotus_test_support PRIVATE
  LOTUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LOTUS_BINARY="$<TARGET_FILE:lotus>")
target_link_libraries(lotus_test_support PUBLIC GTest::gtest)
