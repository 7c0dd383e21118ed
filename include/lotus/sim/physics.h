// MuJoCo ownership and error handling: RAII handles for mjModel/mjData, and process-wide handlers
// that turn MuJoCo errors into exceptions and count warnings (tests fail on any warning).
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <memory>
#include <string>

#include "lotus/core/error.h"

namespace lotus::sim {

// A MuJoCo error (mju_error): a broken model, a failed GL context, an internal failure.
class MujocoError : public Error {
 public:
  using Error::Error;
};

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// Installs mju_user_error (throws MujocoError) and mju_user_warning (logs and counts) once per
// process, and a filter on MuJoCo 2.2's box-box collider that drops its phantom contacts (points
// outside the boxes, deeper than the thinner box; they launch resting objects). Every sim entry
// point calls it; calling it again is free.
void install_mujoco_handlers();

// MuJoCo warnings seen by this process so far, and the text of the last one.
uint64_t mujoco_warning_count();
std::string last_mujoco_warning();

// A deep copy of a model (mj_copyModel); each environment owns one so per-task edits stay local.
ModelPtr copy_model(const mjModel* m);
DataPtr make_data(const mjModel* m);

}  // namespace lotus::sim
