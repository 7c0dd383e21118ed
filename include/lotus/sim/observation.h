// One observation of one environment, with the same content as one frame of a LIBERO-layout
// dataset (obs keys in comments). Produced by the simulator, consumed by policies and features.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace lotus::sim {

struct Observation {
  int image_size = 0;                      // H = W of both cameras
  std::vector<uint8_t> agentview;          // agentview_rgb: H*W*3, rows bottom-up (OpenGL order, as LIBERO stores)
  std::vector<uint8_t> eye_in_hand;        // eye_in_hand_rgb: same layout
  std::array<double, 3> ee_pos{};          // ee_pos: gripper site position (m)
  std::array<double, 3> ee_ori{};          // ee_ori: gripper orientation as axis-angle
  std::array<double, 4> ee_quat{};         // gripper orientation quaternion (x, y, z, w), robosuite's eef_quat
  std::array<double, 6> ee_states{};       // ee_states: ee_pos + ee_ori
  std::array<double, 2> gripper_states{};  // gripper_states: the two finger positions
  std::vector<double> joint_states;        // joint_states: the gripper's actuated coordinates (width documented by sim)
  std::vector<double> object_states;       // lotus_object_states: object poses and fixture joints (`state` modality)
};

}  // namespace lotus::sim
