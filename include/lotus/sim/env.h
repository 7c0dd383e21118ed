// One environment of one task: the world, the Cartesian gripper controller, the fixed initial
// states, observations (rendered or physics-only) and the goal check after every step.
//
//   sim::Env env(sim::get_task("tabletop-goal", "turn_on_the_stove"), cfg.sim);
//   sim::Observation obs = env.reset(0);                  // fixed initial state 0
//   sim::StepResult r = env.step(action, &obs);           // 50 ms of simulated time
//   if (r.success) ...
//
// Action (LIBERO's OSC_POSE convention), 7 numbers clipped to [-1, 1]:
//   [dx, dy, dz]   target position delta, x 0.05 m (world frame)
//   [ax, ay, az]   target rotation delta as an axis-angle vector, x 0.5 rad (world frame)
//   g              gripper: -1 open ... +1 closed (continuous values close part way)
// The deltas move the controller's target, which stays within 3 cm / 0.3 rad of the actual pose
// (so pressing against something does not wind up); force-limited position and velocity servos on
// the gripper's six Cartesian joints follow it (assets/tabletop/gripper_control.xml).
//
// Observation fields (sim::Observation; widths):
//   ee_pos (3), ee_ori (3, axis-angle), ee_quat (4, xyzw), ee_states (6), gripper_states (2: left
//   finger q >= 0, right finger q <= 0, each 0..0.05 m from closed), joint_states (6: the gripper's
//   actuated coordinates x, y, z offsets from the home pose in m, then yaw, pitch, roll in rad),
//   object_states (suite-wide: 7 per suite object = position + quaternion wxyz, in Suite::objects
//   order, then one value per Suite::fixture_joints; see object_state_dim()).
//   Images: agentview and eye_in_hand, image_size^2 * 3, rows bottom-up (OpenGL, as LIBERO).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "lotus/core/action.h"
#include "lotus/sim/observation.h"
#include "lotus/sim/sim_config.h"
#include "lotus/sim/task.h"
#include "lotus/sim/world.h"

namespace lotus::sim {

class Renderer;

inline constexpr double kControlPeriod = 0.05;   // seconds per step (20 Hz)
inline constexpr double kMaxTranslation = 0.05;  // metres per step at |action| = 1
inline constexpr double kMaxRotation = 0.5;      // radians per step at |action| = 1
inline constexpr int kJointStateDim = 6;
inline constexpr int kRobotStateDim = 9;

using Action = lotus::Action;

struct StepResult {
  bool success = false;  // the goal holds after this step
  double reward = 0;     // 1 on success, else 0 (LIBERO's sparse reward)
  bool clipped = false;  // some action entry was outside [-1, 1] and was clipped
};

class Env {
 public:
  // Renders camera images when cfg.render; `render` overrides that. The task must outlive the Env.
  Env(const Task& task, const SimConfig& cfg);
  Env(const Task& task, const SimConfig& cfg, bool render);
  ~Env();
  Env(const Env&) = delete;
  Env& operator=(const Env&) = delete;

  const Task& task() const { return *task_; }
  const Suite& suite() const { return *suite_; }
  const SimConfig& config() const { return cfg_; }
  // Maximum policy steps per episode: the task's horizon x sim.horizon_scale.
  int horizon() const;
  int num_init_states() const { return cfg_.num_init_states; }
  bool renders() const { return renderer_ != nullptr; }
  int image_size() const { return cfg_.image_size; }

  // Restores fixed initial state i (0 <= i < num_init_states()) and returns its observation.
  Observation reset(int init_index);
  // A fresh initial state from the task's distribution (not one of the fixed ones): datagen uses
  // these so demonstrations and evaluation start from different states.
  Observation reset_sampled(uint64_t seed);
  // Restores any full state (e.g. a dataset's init_state) as a new episode.
  Observation reset_to_state(const std::vector<double>& state);
  // The fixed initial state i: computed (with this env's physics, which is then put back) once per
  // process and cached.
  std::vector<double> init_state(int init_index);

  // Advances one control step (kControlPeriod). Fills *obs when given (rendering if enabled).
  StepResult step(const Action& action, Observation* obs = nullptr);
  // The observation of the current state (renders when rendering is on).
  Observation observe();
  void observe(Observation& obs);
  // Renders with a caller's renderer (VectorEnv keeps one per worker thread): obs images are
  // filled even when this Env does not render itself.
  void observe(Observation& obs, Renderer& renderer);

  // The goal holds in the current state.
  bool success() const;
  // Steps since the last reset.
  int steps() const { return steps_; }

  // Full simulator state (see World::state) and its restore; restoring does not reset steps().
  std::vector<double> state() const { return world_.state(); }
  void set_state(const std::vector<double>& s);
  // LIBERO's robot_states row: gripper_states(2), ee_pos(3), ee_quat xyzw(4).
  std::array<double, kRobotStateDim> robot_state(const Observation& obs) const;

  // The controller's target: position of the gripper origin, and yaw/pitch/roll (rad).
  Vec3 target_position() const;
  Vec3 target_rotation() const;
  // Offset from the gripper origin to the end-effector point, in the gripper frame.
  Vec3 ee_offset() const;

  World& world() { return world_; }
  const World& world() const { return world_; }

  // Camera ids (agentview, eye_in_hand) in the world's model.
  std::array<int, 2> cameras() const { return cameras_; }

 private:
  void place_objects(uint64_t seed);
  void settle();
  void fill_lowdim(Observation& obs) const;
  void after_physics();
  void apply_gravity_compensation();

  const Task* task_;
  const Suite* suite_;
  SimConfig cfg_;
  World world_;
  std::unique_ptr<Renderer> renderer_;
  std::array<int, 2> cameras_{};
  int steps_ = 0;
  // ids
  int gripper_body_ = -1, ee_site_ = -1;
  std::array<int, 6> arm_joints_{}, arm_actuators_{}, velocity_actuators_{};
  std::array<int, 2> finger_joints_{}, finger_actuators_{};
  std::vector<int> object_bodies_;   // Suite::objects order
  std::vector<int> fixture_joints_;  // Suite::fixture_joints order
  int knob_joint_ = -1, burner_geom_ = -1;
};

}  // namespace lotus::sim
