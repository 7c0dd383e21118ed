// Tasks and suites of the built-in tabletop benchmark (after LIBERO and dm_control's composer.Task):
// a task is data (scene, objects in play and their initial-state regions, a goal that is a
// conjunction of predicates, a language instruction, the scripted expert's plan) plus the hooks
// that use it (initial states in env.cc, success in predicates.cc, the expert in expert.cc).
// Suites are registered by name and pin the task order.
#pragma once

#include <string>
#include <vector>

#include "lotus/sim/predicates.h"

namespace lotus::sim {

// Where an object starts: uniformly in the xy rectangle of a region site (its box half-sizes), with
// a yaw drawn uniformly from [yaw_lo, yaw_hi] (radians), resting on the region's top face.
struct Placement {
  std::string object;  // body with a free joint
  std::string region;  // site
  double yaw_lo = 0, yaw_hi = 0;
};

// One step of a scripted expert's plan; expert.cc turns each into primitives.
struct Subtask {
  enum class Kind {
    pick_place,    // pick `object` and release it on/in `target` (a region site or an object body)
    open_drawer,   // grasp the handle of drawer `object` (body) and pull it open
    push,          // push `object` along the table until its origin is inside region `target`
    turn_knob,     // grasp knob `object` (body) and turn it by `amount` radians
    close_drawer,  // grasp the handle of drawer `object` (body) and push it shut
    open_door,     // grasp the handle of hinged door `object` (body) and swing it open to `amount` radians
    close_door,    // grasp the handle of hinged door `object` (body) and swing it shut
  };
  Kind kind = Kind::pick_place;
  std::string object;
  std::string target;
  double offset_x = 0, offset_y = 0;  // pick_place: release point offset in the target's frame (m)
  double amount = 0;                  // turn_knob: radians turned; open_door: the angle opened to
  // pick_place into a compartment with a roof over it (a microwave, under a shelf): carry the object
  // to the front (+x) of the target at its height, slide it in along -x, release, slide back out.
  bool from_front = false;
};

// A fixture joint's position in every initial state (a drawer that starts open, a stove that is on).
struct FixtureInit {
  std::string joint;
  double value = 0;
};

// Everything that defines a task.
struct Task {
  std::string suite;                      // e.g. "tabletop-goal"
  std::string name;                       // LIBERO-style file name, e.g. "open_the_middle_drawer_of_the_cabinet"
  std::string language;                   // the instruction: the name with spaces (what LIBERO trains on)
  int index = 0;                          // position in the suite
  int horizon = 0;                        // maximum policy steps per episode (before sim.horizon_scale)
  std::string scene;                      // scene asset, e.g. "tabletop/goal_scene.xml"
  std::vector<std::string> objects;       // movable objects in play (the rest of the scene's are removed)
  std::vector<FixtureInit> fixture_init;  // fixture joints away from their model default at the start
  std::vector<Placement> placements;      // initial-state regions of the objects in play
  std::vector<Predicate> goal;            // success = all of them hold
  std::vector<Subtask> plan;              // the scripted expert's plan
};

// An ordered, named list of tasks (in one scene, or in several: each task names its own).
struct Suite {
  std::string name;         // registry name, e.g. "tabletop-goal"
  std::string description;  // one line
  // Movable objects of the suite's scenes in a fixed order: the layout of `lotus_object_states`. A
  // scene without one of them (the kitchen's scenes each hold a few) gives zeros in its entries.
  std::vector<std::string> objects;
  // Articulated fixture joints appended to `lotus_object_states` (drawers, knob, door); zero where
  // a task's scene has no such joint.
  std::vector<std::string> fixture_joints;
  std::vector<Task> tasks;
  // The lifelong protocol of the paper on this suite (lifelong.base_tasks / tasks_per_stage = 0 take
  // these): tasks of the base stage, then tasks per stage.
  int base_tasks = 6;
  int tasks_per_stage = 1;

  // The task with this name or decimal index; a lotus::Error names the suite and the closest name.
  const Task& task(const std::string& name_or_index) const;
  std::vector<std::string> task_names() const;
};

// Registered suite names in registry order ("tabletop-goal", "tabletop-object", "tabletop-kitchen").
std::vector<std::string> suite_names();
// A suite by name; a lotus::Error lists the suites and the closest name on a typo.
const Suite& get_suite(const std::string& name);
// Shorthand for get_suite(suite).task(task).
const Task& get_task(const std::string& suite, const std::string& task);

// One object's entry in `lotus_object_states`: position (3), then quaternion wxyz (4).
inline constexpr int kObjectPoseDim = 7;
// Width of `lotus_object_states` for a suite: kObjectPoseDim per object plus one per fixture joint.
int object_state_dim(const Suite& suite);

}  // namespace lotus::sim
