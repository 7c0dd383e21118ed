// Training data of the policies, held in memory in the form the networks eat (LibTorch-free):
// the selected demos of some datasets as flat per-frame arrays, plus the window index sets the
// training loops sample from. Windows never cross a segment (skill policies) or a demo (meta
// controller, flat policy); the end of a window is padded by repeating its last frame.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lotus/core/action.h"
#include "lotus/lotus_config.h"
#include "lotus/sim/observation.h"
#include "lotus/skills/segment.h"

namespace lotus::policy {

namespace fs = std::filesystem;

// Which demos of which dataset file to load.
struct DemoSource {
  fs::path dataset;
  std::vector<int> demos;  // indices i of data/demo_i; empty = every demo of the file
};

struct StoredDemo {
  std::string task;      // data::DatasetInfo::task (the name segments use)
  std::string language;  // problem_info.language_instruction
  int demo = 0;          // index i of data/demo_i
  int length = 0;        // frames
  int64_t offset = 0;    // first frame in the store's flat arrays
};

// How much training data one DemoStore may hold: 3/4 of this machine's memory, or
// LOTUS_DATA_MEMORY_GIB when set (bytes).
int64_t demo_store_limit();

class DemoStore {
 public:
  // Loads what cfg.policy.modality needs (images only for rgb, features only for features, object
  // states only for state). A lotus::Error names the file for a missing key or mismatched widths,
  // and says so before the data outgrow demo_store_limit() (how much, after how many demos).
  // Logs (info) the demos, frames and bytes held.
  static DemoStore load(const std::vector<DemoSource>& sources, const LotusConfig& cfg);

  Modality modality = Modality::rgb;
  int image_size = 0;        // rgb
  int proprio_dim = 0;       // concatenation of cfg.policy.proprio keys
  int object_dim = 0;        // state: object_states, then relative_objects x 3 gripper-relative positions
  int relative_objects = 0;  // state, policy.object_relative: how many objects' relative positions
  int object_poses = 0;      // state: objects the data list (policy.object_relative / object_tokens)
  int feature_dim = 0;       // features
  std::string feature_id;    // extractor id of the features (features)
  int64_t frames = 0;
  std::vector<StoredDemo> demos;
  std::vector<float> actions;        // frames x 7
  std::vector<float> proprio;        // frames x proprio_dim
  std::vector<float> objects;        // frames x object_dim
  std::vector<float> features;       // frames x feature_dim
  std::vector<uint8_t> agentview;    // frames x H x W x 3 (stored OpenGL order)
  std::vector<uint8_t> eye_in_hand;  // frames x H x W x 3

  // An empty store for `modality` (in-memory demos, e.g. straight from a scripted expert);
  // relative_objects > 0 appends that many objects' gripper-relative positions (policy.object_relative).
  static DemoStore empty(Modality modality, int relative_objects = 0);
  // Bytes its per-frame arrays hold.
  int64_t bytes() const;
  // Appends one demo recorded as observations + actions (same length): proprio from the
  // proprio keys, objects (state), images (rgb). Features are not supported here.
  void add_demo(const std::string& task, const std::string& language, int demo,
                const std::vector<sim::Observation>& observations, const std::vector<lotus::Action>& actions,
                const std::vector<std::string>& proprio_keys);

  // The stored demo of (task, demo index), or -1.
  int find(const std::string& task, int demo) const;
  // Distinct tasks in load order, with their instruction.
  std::vector<std::pair<std::string, std::string>> tasks() const;
};

// The state modality's object vector of one frame: the object states as they are, then, for the
// first `relative_objects` objects (pos(3) quat(4) each, the built-in layout), object position minus
// the gripper position ee_pos (policy.object_relative). Appended to `out`; throws when object_states
// is too short for that many objects.
void append_object_vector(const double* object_states, int64_t num_states, const double* ee_pos, int relative_objects,
                          std::vector<float>& out);
// The width that vector has.
inline int object_vector_width(int object_states, int relative_objects) { return object_states + 3 * relative_objects; }

// The subgoal frame of frame t in a segment ending at `segment_end` (exclusive): min(end - 1, t + horizon).
int subgoal_index(int t, int segment_end, int horizon);

// Windows of `history` frames (global frame indices into a DemoStore), one starting at every frame.
struct WindowSet {
  int history = 0;
  std::vector<int64_t> frames;   // size() x history
  std::vector<int64_t> subgoal;  // size(): global subgoal frame of the window's last real frame (skill windows)
  std::vector<int> demo;         // size(): stored demo of each window
  int64_t size() const { return static_cast<int64_t>(demo.size()); }
  const int64_t* window(int64_t i) const { return frames.data() + i * history; }
};

// Which stored demos are held out for validation: per task, floor(n * val_fraction) demos chosen
// by a seeded shuffle (at least one demo of a task always stays in training).
std::vector<bool> split_validation(const DemoStore& store, double val_fraction, uint64_t seed);

// Skill windows of one skill: every frame of every segment with segment.skill == skill whose demo
// is in the store (and whose stored demo has use[demo] when `use` is given).
WindowSet skill_windows(const DemoStore& store, const std::vector<skills::Segment>& segments, int skill, int history,
                        int horizon, const std::vector<bool>* use = nullptr);

// Demo windows (flat policy: stride 1; meta-controller: stride query_every): frames t, t+s, ...,
// t+(history-1)s clamped to the demo's last frame, for every start frame t.
WindowSet demo_windows(const DemoStore& store, int history, int stride, const std::vector<bool>* use = nullptr);

// Per-frame skill labels of the stored demos from their segments: skill id and subgoal frame
// (global) of every frame; -1 for demos that have no segment. A lotus::Error when a demo's
// segments overlap or leave frames uncovered.
struct FrameLabels {
  std::vector<int> skill;        // frames
  std::vector<int64_t> subgoal;  // frames
  std::vector<bool> labelled;    // stored demos
};
FrameLabels frame_labels(const DemoStore& store, const std::vector<skills::Segment>& segments, int horizon);

}  // namespace lotus::policy
