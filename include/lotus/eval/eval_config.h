// Config of rollout evaluation and metrics. Owned by the eval room.
#pragma once

#include <string>

#include "lotus/core/config.h"

namespace lotus::eval {

struct EvalConfig : config::Section {
  int episodes = 20;   // E episodes per task, from the first E fixed initial states
  int horizon = 0;     // max policy steps per episode; 0 = the task's own horizon

  template <class V>
  void visit(V& v) {
    v("episodes", episodes, "evaluation episodes per task (from fixed initial states 0..E-1)", 1, 50);
    v("horizon", horizon, "maximum policy steps per episode; 0 = the task's horizon", 0, 100000);
  }
};

}  // namespace lotus::eval
