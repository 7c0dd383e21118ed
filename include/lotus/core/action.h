// The robot's action, one definition for every room: LIBERO's delta end-effector action (OSC_POSE
// controller): 3 position deltas, 3 axis-angle rotation deltas, then the gripper (-1 open, +1 close),
// each in [-1, 1]. Datasets store it as (T, kActionDim) float64.
#pragma once

#include <array>

namespace lotus {

inline constexpr int kActionDim = 7;
using Action = std::array<double, kActionDim>;

}  // namespace lotus
