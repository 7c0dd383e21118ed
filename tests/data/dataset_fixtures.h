// Builds small LIBERO-layout demos and files for the data tests.
#pragma once

#include <filesystem>

#include "lotus/core/rng.h"
#include "lotus/data/dataset.h"

namespace lotus::data::test_fixtures {

// A demo of T frames with every LIBERO key, our extras, and deterministic contents.
inline Demo make_demo(int64_t T, int64_t H, uint64_t seed) {
  Rng rng(seed);
  Demo d;
  auto fill = [&](ArrayF64& a, std::vector<int64_t> shape, double scale) {
    a = ArrayF64(std::move(shape));
    for (auto& v : a.data) v = rng.uniform(-scale, scale);
  };
  fill(d.actions, {T, 7}, 1.0);
  fill(d.states, {T, 40}, 2.0);
  fill(d.robot_states, {T, 9}, 1.0);
  for (const char* key : {kAgentview, kEyeInHand}) {
    ArrayU8 img({T, H, H, 3});
    for (auto& v : img.data) v = static_cast<uint8_t>(rng.randint(0, 256));
    d.images[key] = std::move(img);
  }
  fill(d.lowdim[kJointStates], {T, 4}, 1.0);
  fill(d.lowdim[kGripperStates], {T, 2}, 0.04);
  fill(d.lowdim[kEePos], {T, 3}, 1.0);
  fill(d.lowdim[kEeOri], {T, 3}, 3.0);
  fill(d.lowdim[kEeStates], {T, 6}, 1.0);
  fill(d.lowdim[kObjectStates], {T, 14}, 1.0);
  d.rewards.assign(static_cast<size_t>(T), 0);
  d.rewards.back() = 1;
  d.dones = d.rewards;
  for (int64_t t = 0; t < T; ++t) d.primitive_ids.push_back(static_cast<int32_t>(t * 3 / T));
  d.init_state.assign(d.states.row(0), d.states.row(0) + 40);
  d.model_file = "<mujoco model=\"test\"/>";
  return d;
}

inline DatasetInfo make_info() {
  DatasetInfo i;
  i.env_name = "lotus-tabletop";
  i.env_args = {{"type", 1}, {"env_name", "lotus-tabletop"}, {"env_kwargs", {{"control_freq", 20}}}};
  i.problem_name = "open_the_middle_drawer_of_the_cabinet";
  i.domain_name = "tabletop";
  i.language_instruction = "open the middle drawer of the cabinet";
  i.bddl_file_name = "open_the_middle_drawer_of_the_cabinet";
  i.lotus_meta = {{"suite", "tabletop-goal"}, {"task", i.problem_name}, {"task_index", 0}};
  return i;
}

// Writes `n` demos of lengths 12, 13, ... with 8x8 images.
inline void write_file(const std::filesystem::path& path, int n = 3, int64_t H = 8) {
  DatasetWriter w(path, make_info());
  for (int i = 0; i < n; ++i) w.add_demo(make_demo(12 + i, H, 100 + i));
  w.close();
}

}  // namespace lotus::data::test_fixtures
