// LIBERO/robomimic HDF5 demonstration datasets: reading, writing, validating.
//
// Layout (LIBERO's released demonstration files, robomimic's HDF5 format):
//   /data                      attrs env_name, env_args (JSON), problem_info (JSON with
//                              problem_name, domain_name, language_instruction), bddl_file_name,
//                              macros_image_convention="opengl", num_demos, total, tag
//   /data/demo_<i>             attrs num_samples, model_file, init_state
//       actions (T,7) f64, states (T,S) f64, robot_states (T,9) f64, rewards (T,) u8, dones (T,) u8
//       obs/agentview_rgb, obs/eye_in_hand_rgb (T,H,W,3) u8; obs/joint_states (T,J),
//       obs/gripper_states (T,2), obs/ee_pos (T,3), obs/ee_ori (T,3), obs/ee_states (T,6) f64
// Our additions use names LIBERO does not, and files without them still load:
//   /data attr lotus_meta (JSON: suite, task name/index, primitive names, ...)
//   /data/demo_<i>/lotus_primitive_ids (T,) i32: the scripted expert's primitive per frame
//   /data/demo_<i>/obs/lotus_object_states (T,D) f64: object poses (for the `state` modality)
// Images are stored in LIBERO's OpenGL (upside-down) order; the reader hands them out either way.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lotus/core/action.h"
#include "lotus/core/config.h"
#include "lotus/data/array.h"

namespace lotus::data {

namespace fs = std::filesystem;

// Observation keys.
inline constexpr const char* kAgentview = "agentview_rgb";
inline constexpr const char* kEyeInHand = "eye_in_hand_rgb";
inline constexpr const char* kJointStates = "joint_states";
inline constexpr const char* kGripperStates = "gripper_states";
inline constexpr const char* kEePos = "ee_pos";
inline constexpr const char* kEeOri = "ee_ori";
inline constexpr const char* kEeStates = "ee_states";
inline constexpr const char* kObjectStates = "lotus_object_states";
// Demo-level extra dataset.
inline constexpr const char* kPrimitiveIds = "lotus_primitive_ids";

// One demonstration, T frames.
struct Demo {
  ArrayF64 actions;                        // (T, 7) in [-1, 1]
  ArrayF64 states;                         // (T, S) flattened simulator state before actions[t]
  ArrayF64 robot_states;                   // (T, R) LIBERO: gripper_qpos(2), eef_pos(3), eef_quat(4)
  std::vector<uint8_t> rewards, dones;     // (T,)
  std::map<std::string, ArrayU8> images;   // obs image keys -> (T, H, W, 3)
  std::map<std::string, ArrayF64> lowdim;  // obs float keys -> (T, D)
  std::vector<int32_t> primitive_ids;      // (T,) ground truth primitive per frame; empty if absent
  std::vector<double> init_state;          // attr init_state (= states[0])
  std::string model_file;                  // attr model_file (MJCF XML)

  int64_t length() const { return actions.rows(); }
};

// File-level attributes.
struct DatasetInfo {
  std::string env_name;
  config::Json env_args = config::Json::object();
  std::string problem_name;          // problem_info.problem_name (LIBERO: the problem class, shared by a suite)
  std::string domain_name;           // problem_info.domain_name
  std::string language_instruction;  // problem_info.language_instruction (read: the task name with spaces if none)
  std::string bddl_file_name;
  std::string image_convention = "opengl";
  std::string tag = "libero-v1";
  int64_t num_demos = 0;    // filled by the writer / read from the file
  int64_t total = 0;        // sum of demo lengths
  config::Json lotus_meta;  // our own attribute; null when absent
  // Filled by the reader, never written: the task's identity, lotus_meta.task when the file has it,
  // else the file name without ".hdf5" and a trailing "_demo" (LIBERO names each task's file after
  // its BDDL file; problem_name is the problem class, the same for every task of a suite).
  std::string task;
};

// The task name a dataset file's name gives: "put_the_bowl_on_the_plate_demo.hdf5" ->
// "put_the_bowl_on_the_plate".
std::string task_name_from_file(const fs::path& path);

enum class ImageOrder { stored, upright };

struct ReadOptions {
  bool images = true;                     // read image datasets at all
  std::vector<std::string> image_keys;    // which ones; empty = all present
  ImageOrder order = ImageOrder::stored;  // stored = OpenGL bottom-up, as in the file
  bool states = true;                     // read states / robot_states
};

struct WriterOptions {
  int gzip_level = 4;  // deflate level of image datasets; 0 = none
};

// Writes a dataset atomically: the file is built in memory (data/hdf5_memory.h, so a full disk is
// one clear error, never a libhdf5 crash); close() writes the final attributes, then the bytes to a
// temporary beside `path`, renamed into place. Destroyed without close(), nothing appears at `path`.
// Memory: the file's size while it is built, twice that during close().
class DatasetWriter {
 public:
  DatasetWriter(const fs::path& path, DatasetInfo info, WriterOptions options = {});
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  // Appends data/demo_<n> (n = demos written so far). Checks shapes; images in stored order.
  void add_demo(const Demo& demo);
  void close();
  int64_t demos_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads a dataset lazily: opening reads attributes and the demo list; each read touches only the
// requested demo/keys (images through hyperslabs, one chunk per frame).
class DatasetReader {
 public:
  // Throws lotus::Error naming the file when it is missing, not HDF5, truncated, or lacks /data.
  explicit DatasetReader(const fs::path& path);
  ~DatasetReader();
  DatasetReader(DatasetReader&&) noexcept;
  DatasetReader& operator=(DatasetReader&&) noexcept;

  const fs::path& path() const;
  const DatasetInfo& info() const;
  int num_demos() const;
  // Demo group names in index order: demo_0, demo_1, ... (as in the file, which may skip indices).
  const std::vector<std::string>& demo_names() const;
  // Index i of data/demo_i for the k-th demo in order.
  int demo_index(int k) const;
  int64_t demo_length(int k) const;
  std::vector<std::string> obs_keys(int k) const;
  bool has_primitive_ids() const;

  Demo read_demo(int k, const ReadOptions& options = {}) const;
  // Frames [start, start+count) of one image key: (count, H, W, 3).
  ArrayU8 read_images(int k, const std::string& key, int64_t start, int64_t count,
                      ImageOrder order = ImageOrder::stored) const;
  ArrayF64 read_lowdim(int k, const std::string& key) const;  // obs/<key>
  ArrayF64 read_actions(int k) const;
  std::vector<int32_t> read_primitive_ids(int k) const;  // empty when absent

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One problem found by validate(): which file, demo and key, and what is wrong.
struct Problem {
  std::string file, demo, key, message;
  std::string str() const;  // "file: data/demo_3/obs/ee_pos: message"
};

struct ValidationReport {
  std::vector<Problem> problems;
  bool ok() const { return problems.empty(); }
};

// Checks structure (groups, keys, ranks, shapes, dtypes, lengths) and values (NaN/Inf, action
// range). Never throws for a bad file: unreadable files are reported as problems.
ValidationReport validate(const fs::path& path);

// Dataset files named by the arguments: files as given, folders expanded to their *.hdf5 files
// (sorted). Errors name a missing path.
std::vector<fs::path> expand_dataset_paths(const std::vector<std::string>& paths);

}  // namespace lotus::data
