cmake_minimum_required(VERSION 3.18)
# C is enabled because FindHDF5 needs it (try_compile only works for enabled languages).
project(lotus VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

option(LOTUS_BUILD_TESTS "Build the test suite" ON)
option(LOTUS_BUILD_BENCH "Build the benchmark programs" ON)
option(LOTUS_FUZZ "Build the libFuzzer targets of fuzz/ with ASan and UBSan (clang; scripts/fuzz)" OFF)
if(LOTUS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LOTUS_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++); scripts/fuzz sets it")
  endif()
  # Every room is compiled with the sanitizers, so the fuzz targets see errors inside them.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(Dependencies)
include(LotusHelpers)

# The rooms of the library (folders under src/, each one static library lotus_<room>), in dependency
# order: a room links only rooms before it (eval reads lifelong's header-only algorithm_info.h, no more).
set(LOTUS_ROOMS core data sim features skills nn policy eval lifelong serve)

add_subdirectory(src)
add_subdirectory(apps)
if(LOTUS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LOTUS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(LOTUS_FUZZ)
  add_subdirectory(fuzz)
endif()
