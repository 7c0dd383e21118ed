#include <gtest/gtest.h>

#include "lotus/core/runtime.h"

int main(int argc, char** argv) {
  lotus::runtime::init();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
