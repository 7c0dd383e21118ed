// Test main of the sim tests: any MuJoCo warning during a test fails that test (MuJoCo's own test
// fixture does the same), and MuJoCo errors throw instead of exiting.
#include <gtest/gtest.h>

#include "lotus/sim/physics.h"

namespace {

class MujocoWarningListener : public testing::EmptyTestEventListener {
 public:
  void OnTestStart(const testing::TestInfo&) override { before_ = lotus::sim::mujoco_warning_count(); }
  void OnTestEnd(const testing::TestInfo& info) override {
    uint64_t now = lotus::sim::mujoco_warning_count();
    if (now != before_ && !allowed(info))
      ADD_FAILURE() << (now - before_)
                    << " MuJoCo warning(s) during the test; last: " << lotus::sim::last_mujoco_warning();
  }

 private:
  // Tests that provoke a warning on purpose say so in their name.
  static bool allowed(const testing::TestInfo& info) {
    return std::string(info.name()).find("ExpectsMujocoWarning") != std::string::npos;
  }
  uint64_t before_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  lotus::sim::install_mujoco_handlers();
  testing::UnitTest::GetInstance()->listeners().Append(new MujocoWarningListener);
  return RUN_ALL_TESTS();
}
