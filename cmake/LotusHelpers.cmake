# lotus_add_library(<room> SOURCES ... DEPS ...): the static library lotus_<room>.
function(lotus_add_library room)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(lotus_${room} STATIC ${A_SOURCES})
  target_include_directories(lotus_${room} PUBLIC "${PROJECT_SOURCE_DIR}/include"
                                           PRIVATE "${PROJECT_SOURCE_DIR}/src")
  target_compile_options(lotus_${room} PRIVATE -Wall -Wextra)
  target_link_libraries(lotus_${room} PUBLIC ${A_DEPS} PRIVATE ${A_PRIVATE_DEPS})
endfunction()

# lotus_add_gtest(<name> SOURCES ... DEPS ... [LABELS unit integration] [TIMEOUT s]):
# one test program; each TEST becomes a CTest test (discovered when ctest runs).
function(lotus_add_gtest name)
  cmake_parse_arguments(A "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 600)
  endif()
  add_executable(${name} ${A_SOURCES})
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/tests" "${PROJECT_SOURCE_DIR}/src")
  target_link_libraries(${name} PRIVATE ${A_DEPS} lotus_test_support GTest::gtest GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    LOTUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LOTUS_BINARY="$<TARGET_FILE:lotus>")
  add_dependencies(${name} lotus)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
    PROPERTIES LABELS "${A_LABELS}" TIMEOUT ${A_TIMEOUT})
endfunction()
