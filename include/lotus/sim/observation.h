// One observation of one environment, with the same content as one frame of a LIBERO-layout
// dataset (obs keys in comments). Produced by the simulator, consumed by policies and features.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"
#include "lotus/data/dataset.h"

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

// The float keys of an observation by their dataset name (joint_states, gripper_states, ee_pos,
// ee_ori, ee_states, lotus_object_states), the one place that maps names to fields:
//   lowdim_values: its values (nullptr for another key) and their count;
//   set_lowdim: sets one key; false for another key, a lotus::Error naming the key for a wrong count
//   of a fixed-width key (the vectors joint_states and lotus_object_states take any count).
namespace detail {

// The field of a float key: a fixed array (data, size) or a vector; both null for another key.
template <class O, class A, class V>
void field(O& o, const std::string& key, A** array_data, size_t* array_size, V** vec) {
  *array_data = nullptr;
  *vec = nullptr;
  auto arr = [&](auto& a) {
    *array_data = a.data();
    *array_size = a.size();
  };
  if (key == data::kJointStates)
    *vec = &o.joint_states;
  else if (key == data::kObjectStates)
    *vec = &o.object_states;
  else if (key == data::kGripperStates)
    arr(o.gripper_states);
  else if (key == data::kEePos)
    arr(o.ee_pos);
  else if (key == data::kEeOri)
    arr(o.ee_ori);
  else if (key == data::kEeStates)
    arr(o.ee_states);
}

}  // namespace detail

inline const double* lowdim_values(const Observation& o, const std::string& key, size_t* count) {
  const double* a;
  const std::vector<double>* v;
  size_t n = 0;
  detail::field(o, key, &a, &n, &v);
  if (v) {
    *count = v->size();
    return v->data();
  }
  *count = n;
  return a;
}

inline bool set_lowdim(Observation& o, const std::string& key, const std::vector<double>& values) {
  double* a;
  std::vector<double>* v;
  size_t n = 0;
  detail::field(o, key, &a, &n, &v);
  if (v) {
    *v = values;
    return true;
  }
  if (!a) return false;
  if (values.size() != n) throw Error(strings::format("%s: %zu values, expected %zu", key.c_str(), values.size(), n));
  std::copy(values.begin(), values.end(), a);
  return true;
}

}  // namespace lotus::sim
