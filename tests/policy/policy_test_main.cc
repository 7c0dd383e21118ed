#include <gtest/gtest.h>

#include <cstdlib>

#include "lotus/core/runtime.h"

int main(int argc, char** argv) {
  // LOTUS_TEST_THREADS overrides the thread count (the small networks here run best on 1 thread).
  const char* t = std::getenv("LOTUS_TEST_THREADS");
  lotus::runtime::init(t ? std::atoi(t) : 1);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
