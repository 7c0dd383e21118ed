// Scripted experts: each task's plan (Task::plan) is carried out by motion primitives that read the
// true simulator state (object poses, joint values) and emit LIBERO actions. Every demonstration
// draws its own style from a seed (speed, action noise, hover and carry heights, grasp offsets,
// wait times, optional via points), so no two demonstrations are identical.
//
// Each action comes with the id of the primitive that produced it. The ids are the same in every
// task and suite, so skill discovery can be scored against them (they are stored in datasets as
// `lotus_primitive_ids`, evaluation only; never a learning input):
//   0 reach    move the open gripper to a pre-grasp / pre-push pose
//   1 grasp    descend onto an object or handle and close the fingers
//   2 lift     raise a held object
//   3 carry    move a held object above its destination
//   4 place    lower a held object and open the fingers
//   5 push     push an object along the table with the closed fingers
//   6 pull     pull a grasped drawer handle
//   7 turn     turn a grasped knob (only "turn on the stove" uses it)
//   8 retreat  open (if needed) and move away upwards
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lotus/sim/env.h"

namespace lotus::sim {

enum class Primitive : int32_t { reach = 0, grasp, lift, carry, place, push, pull, turn, retreat };
inline constexpr int kNumPrimitives = 9;

// Primitive names in id order.
const std::vector<std::string>& primitive_names();

// One expert action and its primitive.
struct ExpertAction {
  Action action{};  // what the expert executes (with its style's noise)
  Action clean{};   // the same action without the noise (what the expert means)
  Primitive primitive = Primitive::reach;
};

class Expert {
 public:
  // Plans for env's task from env's current state (call right after a reset). `noise_scale`
  // multiplies the action noise (sim.expert_noise).
  Expert(Env& env, uint64_t seed, double noise_scale = 1.0);
  ~Expert();
  Expert(const Expert&) = delete;
  Expert& operator=(const Expert&) = delete;

  // The next action for the env's current state; false when the plan is exhausted.
  bool next(ExpertAction* out);
  // The current stage, e.g. "pick_place bowl -> plate: place (descend)", for debugging.
  std::string describe() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Which action an episode records: the executed one (noise included, as a teleoperator's recorded
// commands), or the expert's noise-free action while the noisy one is executed (DART-style labels:
// the noise widens the states the demos visit, every label is the expert's correction from there).
enum class ExpertLabel { executed, clean };

// Runs one episode of the expert from the env's current state until success, the plan's end or
// max_steps. Per step it records the pre-step observation (when `record_observations`), the
// pre-step full state, the action (`label`), the primitive and whether the goal holds after the
// step. The executed actions are the same for either label.
//
// success_hold > 0 records on past the first success the way LIBERO's demonstrations were
// collected (its collect_demonstration.py, with 10): the episode ends one step after the goal has
// held for success_hold more consecutive steps (success_hold + 1 steps after the first success; a
// step that loses the goal starts the count again at the next success). The expert goes on with
// its plan (a retreat, say) and, once the plan is over, holds still: no motion, its last gripper
// command. `success` is whether the goal holds after the last recorded step.
struct ExpertEpisode {
  std::vector<Observation> observations;
  std::vector<std::vector<double>> states;
  std::vector<Action> actions;
  std::vector<int32_t> primitives;
  std::vector<uint8_t> solved;  // the goal holds after step t
  bool success = false;
  int length() const { return static_cast<int>(actions.size()); }
};
ExpertEpisode run_expert(Env& env, uint64_t seed, double noise_scale, int max_steps, bool record_observations,
                         ExpertLabel label = ExpertLabel::executed, int success_hold = 0);

}  // namespace lotus::sim
